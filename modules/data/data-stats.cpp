module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
module mimic.data;

namespace mimic::data {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

double episode_return(const Episode& ep) {
  double sum = 0.0;
  for (double r : ep.rewards) sum += r;
  return sum;
}

bool episode_success(const Episode& ep) {
  if (!ep.success.empty()) return ep.success.back() != 0;
  return !ep.terminations.empty() && ep.terminations.back() != 0;
}

DatasetStats compute_stats(const Dataset& d) {
  DatasetStats s;
  s.episodes = static_cast<std::int64_t>(d.episodes.size());
  if (d.episodes.empty()) return s;
  s.min_length = d.episodes.front().n_steps();
  s.max_length = s.min_length;
  s.return_min = episode_return(d.episodes.front());
  s.return_max = s.return_min;
  double sum = 0.0;
  bool from_infos = false, from_terms = false;
  for (const auto& ep : d.episodes) {
    const double r = episode_return(ep);
    s.steps += ep.n_steps();
    s.min_length = std::min(s.min_length, ep.n_steps());
    s.max_length = std::max(s.max_length, ep.n_steps());
    s.return_min = std::min(s.return_min, r);
    s.return_max = std::max(s.return_max, r);
    sum += r;
    if (episode_success(ep)) ++s.successes;
    (ep.success.empty() ? from_terms : from_infos) = true;
    for (const auto& [key, value] : ep.labels) ++s.labels[key][value];
  }
  s.return_mean = sum / static_cast<double>(s.episodes);
  double var = 0.0;
  for (const auto& ep : d.episodes) var += std::pow(episode_return(ep) - s.return_mean, 2);
  s.return_std = std::sqrt(var / static_cast<double>(s.episodes));
  s.success_rate = static_cast<double>(s.successes) / static_cast<double>(s.episodes);
  s.success_source = from_infos && from_terms ? "mixed" : from_infos ? "infos/success" : "terminations";
  return s;
}

std::string format_stats(const DatasetStats& s) {
  std::string out = "episodes: " + std::to_string(s.episodes) + "\n";
  const double mean_len = s.episodes > 0 ? static_cast<double>(s.steps) / static_cast<double>(s.episodes) : 0.0;
  out += "steps: " + std::to_string(s.steps) + " (length min " + std::to_string(s.min_length) + ", mean " +
         fmt("%.1f", mean_len) + ", max " + std::to_string(s.max_length) + ")\n";
  out += "return: mean " + fmt("%.6g", s.return_mean) + ", std " + fmt("%.6g", s.return_std) + ", min " +
         fmt("%.6g", s.return_min) + ", max " + fmt("%.6g", s.return_max) + "\n";
  out += "success rate: " + fmt("%.3f", s.success_rate) + " (" + std::to_string(s.successes) + "/" +
         std::to_string(s.episodes) + ", from " + (s.success_source.empty() ? "terminations" : s.success_source) +
         ")\n";
  for (const auto& [key, values] : s.labels) {
    out += key + ":";
    bool first = true;
    for (const auto& [value, n] : values) {
      out += (first ? " " : ", ") + value + " " + std::to_string(n) + " (" +
             fmt("%.1f", 100.0 * static_cast<double>(n) / static_cast<double>(s.episodes)) + "%)";
      first = false;
    }
    out += "\n";
  }
  return out;
}

}  // namespace mimic::data
