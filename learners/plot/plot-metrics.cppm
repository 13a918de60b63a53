module;
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
export module mimic.learners.plot:metrics;
import mimic.core;

export namespace mimic::learners::plot {

/// One row of a run's metrics.csv (columns step, epoch, loss, eval_success, eval_reward; empty
/// cells are NaN). Unknown extra columns are ignored, so the file may grow new columns.
struct MetricsRow {
  std::int64_t step = 0;      // optimiser steps so far
  int epoch = 0;              // epoch / DAgger round / REINFORCE iteration (0-based); −1 marks the final evaluation
  double loss = 0.0;          // mean training loss of that epoch (NaN when not recorded)
  double eval_success = 0.0;  // success rate of the evaluation after it (NaN when none ran)
  double eval_reward = 0.0;   // average return of that evaluation (NaN when none ran)
};

/// A run's metrics: the training rows in file order and the final evaluation (the epoch −1 row).
struct RunMetrics {
  std::vector<MetricsRow> rows;  // (epochs)
  std::optional<MetricsRow> final_eval;
  /// The last training row's step (0 without rows): where the final evaluation is drawn.
  [[nodiscard]] std::int64_t last_step() const;
};

/// Parses metrics.csv text; `name` (the path) prefixes every error. Needs the columns step and
/// loss; a malformed number names its line and column.
core::Expected<RunMetrics> parse_metrics_csv(std::string_view text, const std::string& name);

/// Reads and parses a metrics.csv file; a missing file is one error naming the path.
core::Expected<RunMetrics> read_metrics_csv(const std::string& path);

}  // namespace mimic::learners::plot
