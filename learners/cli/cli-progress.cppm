module;
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
export module mimic.learners.cli:progress;
import mimic.core;

export namespace mimic::learners::cli {

/// How training progress is shown on stderr.
enum class ProgressStyle {
  bar,    // a terminal: one line redrawn in place (\r, erase to end of line), throttled
  plain,  // a file or pipe: one complete line at every tenth of the run (and at its end)
  off,    // nothing
};

/// "auto" (a bar when `stream` is a terminal and TERM is not "dumb", plain lines otherwise),
/// "bar", "plain" or "off"; anything else is an error naming the valid values.
core::Expected<ProgressStyle> parse_progress_style(const std::string& name, std::FILE* stream);

/// "4.2s", "3m07s", "1h02m" (the ETA and elapsed fields).
std::string format_duration(double seconds);

/// One training run's progress on stderr: `dagger: round 3/10, 4750 samples, 1234 steps, 85.3 steps/s, ETA 1m12s`.
/// The label ("dagger: round") stays the first thing on every plain line, so scripts can wait for it.
/// Rate is optimiser steps (or iterations) per second of wall time since construction; the ETA is
/// elapsed · (1 − f)/f for the caller's fraction f of the work done, which need not be done/total
/// (DAgger's later rounds train on more data and take longer).
class Progress {
 public:
  /// Seconds on a monotonic clock; tests pass a fake one.
  using Clock = std::function<double()>;
  /// `label` e.g. "bc: epoch"; `rate_unit` e.g. "steps" or "it"; `total` units (epochs, rounds, ...).
  Progress(std::FILE* stream, ProgressStyle style, std::string label, std::string rate_unit, int total,
           Clock clock = {});
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  /// Ends a bar still on screen with a newline.
  ~Progress();

  /// After `done` of `total` units: `count` steps so far (the rate's numerator), `fraction` of the
  /// work done (< 0: done/total), `extra` text after the unit count ("4750 samples", may be empty).
  void update(int done, std::int64_t count, double fraction = -1.0, const std::string& extra = "");
  /// A resumed run: `done` units and `count` steps were finished before this process started, so
  /// they count toward neither the rate nor the ETA's elapsed time.
  void set_start(int done, std::int64_t count);
  /// Erases a bar that is on screen so another line can be printed; the next update redraws it.
  void clear();
  /// Ends a bar with a newline (idempotent); plain mode prints nothing more.
  void finish();

  /// The text of one line for these numbers (no \r or newline): what plain mode prints.
  [[nodiscard]] std::string line(int done, std::int64_t count, double fraction, double elapsed,
                                 const std::string& extra) const;
  /// The style in use.
  [[nodiscard]] ProgressStyle style() const { return style_; }
  /// Lines (plain) or redraws (bar) written so far.
  [[nodiscard]] int writes() const { return writes_; }

 private:
  [[nodiscard]] double now() const;
  std::FILE* stream_;
  ProgressStyle style_;
  std::string label_, rate_unit_;
  int total_;
  Clock clock_;
  double start_ = 0.0;
  int start_done_ = 0;
  std::int64_t start_count_ = 0;
  double last_draw_ = -1e300;
  int last_plain_tenth_ = 0;  // highest tenth of the run already printed in plain mode
  bool on_screen_ = false;    // a bar line without its newline is on the terminal
  int writes_ = 0;
};

/// DAgger's fraction of the run's optimiser steps done after `rounds_done` of `rounds` rounds, for
/// the ETA: round j trains `epochs` epochs of samples_j // batch_size batches, and the rounds still to
/// come are assumed to grow the data as the finished ones did on average (from `initial_samples` to
/// `samples_now`). The 571 handout loop (250 samples, +500 a round, 400 epochs of batches of 32)
/// gives 2800 / 310400 after its first round.
double dagger_work_fraction(std::int64_t steps_done, int rounds_done, int rounds, int epochs, int batch_size,
                            std::int64_t initial_samples, std::int64_t samples_now);

/// A stream for the learners' handout lines that first erases `progress`'s bar when stdout and stderr
/// are one terminal, so a loss line never lands after the bar's text. Otherwise returns stdout itself.
/// The returned stream (when not stdout) is flushed per line and must be closed with close_progress_stdout.
std::FILE* progress_aware_stdout(Progress& progress);
/// Closes a stream from progress_aware_stdout (no-op for stdout).
void close_progress_stdout(std::FILE* stream);

}  // namespace mimic::learners::cli
