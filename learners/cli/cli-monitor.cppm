module;
#include <cstdint>
export module mimic.learners.cli:monitor;
import mimic.core;
import mimic.envs.api;
import mimic.nn;
import mimic.policies;
import mimic.learners.common;
import :run_folder;

export namespace mimic::learners::cli {

/// A training run's periodic evaluation: every `every` epochs/rounds/iterations the policy is
/// evaluated with `protocol` (a "[periodic eval]" line on stderr, the metrics.csv evaluation
/// columns), best.ckpt follows the best success rate (ties keep the earlier one), and a copy of the
/// last finite weights is kept for the NaN stop.
struct Monitor {
  const envs::Env& env;
  policies::Policy& policy;
  RunFolder& run;
  EvalProtocol protocol;     // the periodic protocol (its own streams, so it never changes the run)
  int every = 0;             // evaluate after every `every` units (0 = never)
  double best = -1.0;        // best periodic success rate so far
  bool saved_best = false;   // best.ckpt has been written
  nn::ParamSet last_good;    // the weights after unit last_good_epoch, the last that left them finite
  int last_good_epoch = -1;  // the unit last_good belongs to (-1: none yet, the initial weights)

  /// Whether a periodic evaluation (and its line) follows unit `epoch` (0-based).
  [[nodiscard]] bool due(int epoch) const;
  /// After unit `epoch` at optimiser step `step` with mean loss `loss`: the evaluation when due,
  /// the metrics.csv row, the last-good copy; metrics.csv is flushed after an evaluation. `unit`
  /// names the unit in the line ("epoch", "round", "iteration").
  core::Expected<void> after(int epoch, std::int64_t step, double loss, const char* unit);
};

/// The final evaluation's report: the `test k` lines and the course summary on stdout (flushed),
/// then, for envs with routes (pointmaze-course), the route split of the successes on stderr.
void print_final_summary(const EvalResult& result);

}  // namespace mimic::learners::cli
