module;
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>
module mimic.data;

import :pyjson;

namespace mimic::data::pyjson {

std::string quote_specials(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 16);
  bool in_string = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < s.size())
        out += s[++i];
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
    } else if (s.substr(i, 9) == "-Infinity") {
      out += "\"-Infinity\"";
      i += 8;
    } else if (s.substr(i, 8) == "Infinity") {
      out += "\"Infinity\"";
      i += 7;
    } else if (s.substr(i, 3) == "NaN") {
      out += "\"NaN\"";
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // Python writes floats with a '.' or exponent; keep them floats for json.loads too.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

bool special_value(std::string_view text, double& out) {
  if (text == "Infinity")
    out = std::numeric_limits<double>::infinity();
  else if (text == "-Infinity")
    out = -std::numeric_limits<double>::infinity();
  else if (text == "NaN")
    out = std::numeric_limits<double>::quiet_NaN();
  else
    return false;
  return true;
}

}  // namespace mimic::data::pyjson
