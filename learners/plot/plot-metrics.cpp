module;
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>
module mimic.learners.plot;
import mimic.core;

namespace mimic::learners::plot {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      out.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// "" → NaN; otherwise the whole cell must be a number (strtod also accepts "nan" and "inf").
std::optional<double> number(std::string_view cell) {
  cell = trim(cell);
  if (cell.empty()) return kNaN;
  const std::string s(cell);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

std::int64_t RunMetrics::last_step() const { return rows.empty() ? 0 : rows.back().step; }

core::Expected<RunMetrics> parse_metrics_csv(std::string_view text, const std::string& name) {
  auto bad = [&](std::string why) {
    return core::make_error(core::ErrorCode::corrupt, "metrics " + name + ": " + why);
  };
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '\n') {
      const auto line = trim(text.substr(start, i - start));
      if (!line.empty()) lines.push_back(line);
      start = i + 1;
    }
  }
  if (lines.empty()) return bad("empty file (expected a header line)");
  const auto header = split(lines[0]);
  int c_step = -1, c_epoch = -1, c_loss = -1, c_success = -1, c_reward = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    const auto h = trim(header[i]);
    const int idx = static_cast<int>(i);
    if (h == "step")
      c_step = idx;
    else if (h == "epoch")
      c_epoch = idx;
    else if (h == "loss")
      c_loss = idx;
    else if (h == "eval_success")
      c_success = idx;
    else if (h == "eval_reward")
      c_reward = idx;
  }
  if (c_step < 0 || c_loss < 0)
    return bad("the header needs the columns step and loss, got '" + std::string(lines[0]) + "'");
  RunMetrics out;
  for (std::size_t l = 1; l < lines.size(); ++l) {
    const auto cells = split(lines[l]);
    std::vector<double> v(5, kNaN);
    const int cols[5] = {c_step, c_epoch, c_loss, c_success, c_reward};
    for (int k = 0; k < 5; ++k) {
      if (cols[k] < 0) continue;
      if (cols[k] >= static_cast<int>(cells.size())) {
        return bad("line " + std::to_string(l + 1) + " has " + std::to_string(cells.size()) + " cells, expected " +
                   std::to_string(header.size()));
      }
      const auto x = number(cells[cols[k]]);
      if (!x) {
        return bad("line " + std::to_string(l + 1) + ", column " + std::string(trim(header[cols[k]])) + ": '" +
                   std::string(trim(cells[cols[k]])) + "' is not a number");
      }
      v[k] = *x;
    }
    MetricsRow r;
    r.step = std::isfinite(v[0]) ? static_cast<std::int64_t>(v[0]) : 0;
    r.epoch = std::isfinite(v[1]) ? static_cast<int>(v[1]) : static_cast<int>(out.rows.size());
    r.loss = v[2];
    r.eval_success = v[3];
    r.eval_reward = v[4];
    if (r.epoch < 0)
      out.final_eval = r;
    else
      out.rows.push_back(r);
  }
  return out;
}

core::Expected<RunMetrics> read_metrics_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::make_error(core::ErrorCode::not_found, "metrics " + path + ": cannot open (no such file?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_metrics_csv(ss.str(), path);
}

}  // namespace mimic::learners::plot
