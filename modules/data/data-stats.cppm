module;
#include <cstdint>
#include <map>
#include <string>
export module mimic.data:stats;

import :dataset;

export namespace mimic::data {

/// Summary numbers for `mimic dataset info`.
struct DatasetStats {
  std::int64_t episodes = 0;
  std::int64_t steps = 0;
  std::int64_t min_length = 0;
  std::int64_t max_length = 0;
  double return_mean = 0.0;  // undiscounted episode return
  double return_std = 0.0;   // population standard deviation
  double return_min = 0.0;
  double return_max = 0.0;
  std::int64_t successes = 0;
  double success_rate = 0.0;
  std::string success_source;                                         // "infos/success", "terminations" or "mixed"
  std::map<std::string, std::map<std::string, std::int64_t>> labels;  // label key -> value -> episodes
};

/// Sum of an episode's rewards.
double episode_return(const Episode& episode);

/// Whether an episode succeeded: its last infos/success value when present, else whether its
/// last step terminated (the brief's rule; datasets without either count as failures).
bool episode_success(const Episode& episode);

/// Computes the statistics of a dataset (all zeros for an empty one).
DatasetStats compute_stats(const Dataset& dataset);

/// Multi-line, human-readable summary, one "key: value" per line, e.g.
/// "episodes: 200", "steps: 41234 (length min 120, mean 206.2, max 300)",
/// "return: mean -3.009, std 1.2, min -4.916, max -1.552", "success rate: 0.985 (197/200, from infos/success)",
/// "route: left 104 (52.0%), right 96 (48.0%)".
std::string format_stats(const DatasetStats& stats);

}  // namespace mimic::data
