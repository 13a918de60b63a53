module;
#include <cstdint>
#include <string>
export module mimic.learners.diffusion:records;
import mimic.core;

// runs/NAME/metrics.csv of a diffusion run, in the columns every `mimic train` run writes
// (step, epoch, loss, eval_success, eval_reward; learners/cli/train-run.cpp), so mimic.learners.plot
// draws loss.png / success.png from it and `mimic plot runs/NAME` works on diffusion runs too.
export namespace mimic::learners::diffusion {

/// The metrics of one run, kept as the file's text and written atomically (temp + rename).
/// Its whole state (text and the running loss sum) goes into --resume snapshots, so a resumed run
/// writes the same bytes as an uninterrupted one.
class Records {
 public:
  /// Metrics go to dir/metrics.csv.
  explicit Records(std::string dir);
  /// Row cadence: one loss row per `every` steps (the mean loss of those steps); `per_epoch`
  /// steps make one pass over the windows (the epoch column). Call before the first step.
  void set_cadence(std::int64_t every, std::int64_t per_epoch);
  /// After optimiser step `step` (1-based) with its loss: adds a row when one is due.
  void step(std::int64_t step, double loss);
  /// A periodic evaluation after `step`: fills the eval cells of that step's row (or adds a row
  /// with the running mean loss of the row in progress) and rewrites metrics.csv.
  core::Expected<void> eval(std::int64_t step, double success_rate, double avg_reward);
  /// The final evaluation (the epoch −1 row, as train-run.cpp writes it) and the final write.
  core::Expected<void> final_eval(double success_rate, double avg_reward);
  /// Writes dir/metrics.csv atomically.
  [[nodiscard]] core::Expected<void> flush() const;

  /// The file's text so far (for snapshots) and the loss sum / count of the unfinished row.
  [[nodiscard]] const std::string& csv() const { return csv_; }
  [[nodiscard]] double pending_sum() const { return sum_; }
  [[nodiscard]] std::int64_t pending_count() const { return n_; }
  /// Restores the state a snapshot recorded.
  void restore(std::string csv, double pending_sum, std::int64_t pending_count);

 private:
  std::string dir_;
  std::string csv_;
  std::int64_t every_ = 1, per_epoch_ = 1;
  double sum_ = 0;
  std::int64_t n_ = 0;
};

/// The loss-row cadence of a run: one row per epoch for epoch-based recipes, else every
/// min(500, total/20) steps (the printed "Iteration" lines are every 500; short runs still get ~20 rows).
std::int64_t metrics_every(std::int64_t total_steps, std::int64_t per_epoch, bool epoch_based);

}  // namespace mimic::learners::diffusion
