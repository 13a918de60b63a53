module;
#include <optional>
#include <span>
#include <string>
#include <vector>
export module mimic.learners.plot:runs;
import mimic.core;
import :chart;
import :metrics;

export namespace mimic::learners::plot {

/// The final evaluation of a run, from its eval.json.
struct FinalEval {
  double success_rate = 0.0;
  double wilson_low = 0.0;
  double wilson_high = 0.0;
  double avg_reward_success = 0.0;
  double avg_reward_all = 0.0;
  int episodes = 0;
};

/// What the plots show of one run folder (runs/NAME/).
struct RunInfo {
  std::string dir;   // as given
  std::string name;  // the folder's last path component (legend text)
  std::string env;   // from config.json ("" when absent)
  std::string algo;
  std::string policy;
  int periodic_episodes = 0;  // episodes of each periodic evaluation (config eval_every_episodes; 0 = unknown)
  RunMetrics metrics;         // metrics.csv
  std::optional<FinalEval> final_eval;  // eval.json, absent while a run is still training
};

/// Reads runs/NAME/metrics.csv (required), config.json and eval.json (both optional). Errors name
/// the folder and the file.
core::Expected<RunInfo> read_run(const std::string& dir);

/// The training-loss chart of the runs, one curve per run against optimiser steps (log y when
/// every loss is positive and they span more than two decades).
Chart loss_chart(std::span<const RunInfo> runs);

/// The success-rate chart: periodic evaluations as lines, each run's final evaluation as a
/// diamond with its 95 % Wilson interval, y fixed to [0, 1].
Chart success_chart(std::span<const RunInfo> runs);

/// Writes run_dir/loss.png and run_dir/success.png from the folder's metrics.csv (and eval.json):
/// what every `mimic train` / `mimic main` run calls once it has written its metrics.
core::Expected<void> write_run_plots(const std::string& run_dir);

/// Overlays several runs in one PNG with two panels, loss and success (`mimic plot … --out F.png`).
core::Expected<void> write_overlay_plot(std::span<const std::string> run_dirs, const std::string& out_png,
                                        const std::string& caption = "");

}  // namespace mimic::learners::plot
