module;
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>
module mimic.learners.common;
import mimic.core;

namespace mimic::learners {
namespace {

using core::ErrorCode;
using core::make_error;

std::string_view type_name(ConfigType type) {
  switch (type) {
    case ConfigType::integer:
      return "integer";
    case ConfigType::real:
      return "real";
    case ConfigType::boolean:
      return "boolean";
    case ConfigType::text:
      return "text";
  }
  return "?";
}

// Parses `text` as `type` and returns its canonical text, or an empty optional-like flag.
bool canonical(ConfigType type, std::string_view text, std::string& out) {
  switch (type) {
    case ConfigType::integer: {
      std::int64_t v = 0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
      if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return false;
      out = std::to_string(v);
      return true;
    }
    case ConfigType::real: {
      double v = 0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
      if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v)) return false;
      char buf[64];
      const auto w = std::to_chars(buf, buf + sizeof(buf), v);
      out.assign(buf, w.ptr);
      return true;
    }
    case ConfigType::boolean:
      if (text == "true" || text == "1" || text == "True") return out = "true", true;
      if (text == "false" || text == "0" || text == "False") return out = "false", true;
      return false;
    case ConfigType::text:
      out = std::string(text);
      return true;
  }
  return false;
}

}  // namespace

Config::Config(std::string owner, std::vector<ConfigKey> keys) : owner_(std::move(owner)), keys_(std::move(keys)) {
  values_.reserve(keys_.size());
  for (const auto& key : keys_) {
    std::string value;
    core::check(canonical(key.type, key.default_value, value), "Config: default of '" + key.name + "' does not parse");
    values_.push_back(value);
  }
}

std::size_t Config::index_of(std::string_view key) const {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i].name == key) return i;
  }
  return keys_.size();
}

bool Config::has(std::string_view key) const { return index_of(key) < keys_.size(); }

std::string Config::key_list() const {
  std::string list;
  for (const auto& key : keys_) {
    if (!list.empty()) list += ", ";
    list += key.name;
  }
  return list;
}

// Keys that existed under another name, so that an old --set, --config file or run folder gets told
// what to write instead of only "unknown".
constexpr std::pair<std::string_view, std::string_view> kRenamedKeys[] = {
    {"normalize_returns", "return_normalization (true = batch, false = none)"},
};

core::Expected<void> Config::set(std::string_view key, std::string_view value) {
  const std::size_t i = index_of(key);
  if (i == keys_.size()) {
    for (const auto& [old_name, now] : kRenamedKeys) {
      if (key == old_name) {
        return make_error(ErrorCode::invalid_argument,
                          "config key '" + std::string(key) + "' was renamed; use " + std::string(now));
      }
    }
    return make_error(ErrorCode::invalid_argument,
                      "unknown config key '" + std::string(key) + "' for " + owner_ + "; valid: " + key_list());
  }
  std::string parsed;
  if (!canonical(keys_[i].type, value, parsed)) {
    return make_error(ErrorCode::invalid_argument, "config key '" + std::string(key) + "' needs a " +
                                                       std::string(type_name(keys_[i].type)) + ", got '" +
                                                       std::string(value) + "'");
  }
  values_[i] = parsed;
  return {};
}

core::Expected<void> Config::assign(std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return make_error(ErrorCode::invalid_argument,
                      "--set expects key=value, got '" + std::string(assignment) + "'; valid keys: " + key_list());
  }
  return set(assignment.substr(0, eq), assignment.substr(eq + 1));
}

core::Expected<void> Config::merge_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(ErrorCode::not_found, "cannot open config file").with_context(path);
  const nlohmann::json doc = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object()) {
    return make_error(ErrorCode::invalid_argument, "config file is not a JSON object").with_context(path);
  }
  for (const auto& [key, value] : doc.items()) {
    std::string text;
    if (value.is_string()) {
      text = value.get<std::string>();
    } else if (value.is_boolean()) {
      text = value.get<bool>() ? "true" : "false";
    } else if (value.is_number()) {
      text = value.dump();
    } else {
      return make_error(ErrorCode::invalid_argument, "config key '" + key + "' must be a number, boolean or string")
          .with_context(path);
    }
    if (auto ok = set(key, text); !ok) return ok.error().with_context(path);
  }
  return {};
}

std::int64_t Config::integer(std::string_view key) const {
  const std::size_t i = index_of(key);
  core::check(i < keys_.size() && keys_[i].type == ConfigType::integer, "Config::integer: not an integer key");
  return std::stoll(values_[i]);
}

double Config::real(std::string_view key) const {
  const std::size_t i = index_of(key);
  core::check(i < keys_.size() && keys_[i].type == ConfigType::real, "Config::real: not a real key");
  return std::stod(values_[i]);
}

bool Config::boolean(std::string_view key) const {
  const std::size_t i = index_of(key);
  core::check(i < keys_.size() && keys_[i].type == ConfigType::boolean, "Config::boolean: not a boolean key");
  return values_[i] == "true";
}

const std::string& Config::text(std::string_view key) const {
  const std::size_t i = index_of(key);
  core::check(i < keys_.size() && keys_[i].type == ConfigType::text, "Config::text: not a text key");
  return values_[i];
}

std::string Config::to_json() const {
  nlohmann::ordered_json doc = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    switch (keys_[i].type) {
      case ConfigType::integer:
        doc[keys_[i].name] = std::stoll(values_[i]);
        break;
      case ConfigType::real:
        doc[keys_[i].name] = std::stod(values_[i]);
        break;
      case ConfigType::boolean:
        doc[keys_[i].name] = values_[i] == "true";
        break;
      case ConfigType::text:
        doc[keys_[i].name] = values_[i];
        break;
    }
  }
  return doc.dump(2);
}

std::string Config::describe() const {
  std::ostringstream out;
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    out << keys_[i].name << " (" << type_name(keys_[i].type) << ", default " << keys_[i].default_value
        << "): " << keys_[i].help << "\n";
  }
  return out.str();
}

}  // namespace mimic::learners
