module;
#include <cstdint>
#include <map>
#include <optional>
#include <string>
export module mimic.learners.cli:run_folder;
import mimic.core;
import mimic.policies;
import mimic.learners.common;

export namespace mimic::learners::cli {

/// Everything a training run writes under runs/NAME/, kept in memory and flushed atomically file
/// by file: metrics.csv, checkpoints carrying the run's metadata, config.json, eval.json, plots.
struct RunFolder {
  std::string dir;                                                     // runs/NAME
  std::string metrics = "step,epoch,loss,eval_success,eval_reward\n";  // metrics.csv so far (header + rows)
  std::map<std::string, std::string> meta;                             // checkpoint metadata (env, protocol, ...)

  /// dir/name.
  [[nodiscard]] std::string path(const std::string& name) const;
  /// Appends a metrics.csv row; the two evaluation columns stay empty without `eval`.
  void metric(std::int64_t step, int epoch, double loss, std::optional<EvalResult> eval = std::nullopt);
  /// Writes metrics.csv (atomically).
  [[nodiscard]] core::Expected<void> flush_metrics() const;
  /// Saves `policy` as dir/name with the run's metadata.
  [[nodiscard]] core::Expected<void> save(const std::string& name, const policies::Policy& policy) const;
};

/// Creates the run folder `dir` (and its parents) and fills the checkpoint metadata from the plan
/// and config: env, algo, episode length, evaluation protocol, seed and course.
core::Expected<RunFolder> open_run_folder(const std::string& dir, const RunPlan& plan, const Config& config,
                                          int episode_length, std::uint64_t seed);

/// Writes config.json: env, algo, policy, course, the policy's architecture and every config key.
core::Expected<void> write_run_config(const RunFolder& run, const RunPlan& plan,
                                      const policies::PolicySpec& architecture, const Config& config);

/// Records the final evaluation: its metrics.csv row (at `step`, epoch -1, no loss), metrics.csv
/// and eval.json.
core::Expected<void> write_final_eval(RunFolder& run, std::int64_t step, const EvalResult& result, std::uint64_t seed);

/// loss.png and success.png from the files written so far (mimic.learners.plot); a plot that
/// cannot be drawn is a warning on stderr and never fails a finished run.
void write_run_plots_or_warn(const RunFolder& run);

}  // namespace mimic::learners::cli
