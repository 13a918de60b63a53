module;
#include <sys/types.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
module mimic.learners.cli;
import mimic.core;

namespace mimic::learners::cli {

namespace {

constexpr double kBarInterval = 0.1;  // seconds between redraws: a terminal need not see every epoch
constexpr int kBarWidth = 24;

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// 3 significant digits for rates from 0.001/s to millions/s.
std::string rate_text(double r) {
  if (!std::isfinite(r)) return "-";
  // Thresholds just below the decade so that 99.99 prints as "100", not "100.0".
  return fixed(r, r >= 99.95 ? 0 : r >= 9.995 ? 1 : r >= 0.9995 ? 2 : 3);
}

}  // namespace

core::Expected<ProgressStyle> parse_progress_style(const std::string& name, std::FILE* stream) {
  if (name == "bar") return ProgressStyle::bar;
  if (name == "plain") return ProgressStyle::plain;
  if (name == "off") return ProgressStyle::off;
  if (name == "auto") {
    const char* term = std::getenv("TERM");
    const bool dumb = term != nullptr && std::strcmp(term, "dumb") == 0;
    return stream && ::isatty(::fileno(stream)) && !dumb ? ProgressStyle::bar : ProgressStyle::plain;
  }
  return core::make_error(core::ErrorCode::invalid_argument,
                          "unknown progress style '" + name + "'; valid: auto, bar, plain, off");
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) return fixed(seconds, 1) + "s";
  const auto s = static_cast<long long>(std::llround(seconds));
  char buf[64];
  if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
  }
  return buf;
}

Progress::Progress(std::FILE* stream, ProgressStyle style, std::string label, std::string rate_unit, int total,
                   Clock clock)
    : stream_(stream),
      style_(style),
      label_(std::move(label)),
      rate_unit_(std::move(rate_unit)),
      total_(std::max(total, 1)),
      clock_(std::move(clock)) {
  start_ = now();
}

Progress::~Progress() { finish(); }

double Progress::now() const {
  if (clock_) return clock_();
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Progress::set_start(int done, std::int64_t count) {
  start_done_ = done;
  start_count_ = count;
  last_plain_tenth_ = static_cast<int>(static_cast<std::int64_t>(done) * 10 / total_);
}

std::string Progress::line(int done, std::int64_t count, double fraction, double elapsed,
                           const std::string& extra) const {
  if (fraction < 0) fraction = static_cast<double>(done) / total_;
  fraction = std::clamp(fraction, 0.0, 1.0);
  // Only this process's share of the work: a resumed run started at start_done_ of total_.
  const double f0 = std::clamp(static_cast<double>(start_done_) / total_, 0.0, fraction);
  const double share = fraction - f0;
  std::string s = label_ + " " + std::to_string(done) + "/" + std::to_string(total_);
  if (!extra.empty()) s += ", " + extra;
  s += ", " + std::to_string(count) + " " + rate_unit_;
  s += ", " + rate_text(elapsed > 0 ? static_cast<double>(count - start_count_) / elapsed : NAN) + " " + rate_unit_ +
       "/s";
  s += ", " + format_duration(elapsed) + " elapsed";
  s += ", ETA " + (share > 0 ? format_duration(elapsed * (1.0 - fraction) / share) : std::string("?"));
  return s;
}

void Progress::update(int done, std::int64_t count, double fraction, const std::string& extra) {
  if (style_ == ProgressStyle::off || stream_ == nullptr) return;
  const double t = now();
  const double elapsed = t - start_;
  const bool last = done >= total_;
  if (style_ == ProgressStyle::plain) {
    const int tenth = static_cast<int>(static_cast<std::int64_t>(done) * 10 / total_);
    if (tenth <= last_plain_tenth_) return;  // at most one line per tenth of the run; the last always has one
    last_plain_tenth_ = tenth;
    std::fprintf(stream_, "%s\n", line(done, count, fraction, elapsed, extra).c_str());
    std::fflush(stream_);
    ++writes_;
    return;
  }
  if (!last && t - last_draw_ < kBarInterval) return;
  last_draw_ = t;
  const double f = std::clamp(fraction < 0 ? static_cast<double>(done) / total_ : fraction, 0.0, 1.0);
  const int filled = static_cast<int>(f * kBarWidth);
  std::string bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
                    std::string(static_cast<std::size_t>(kBarWidth - filled), '-') + "] ";
  char pct[16];
  std::snprintf(pct, sizeof pct, "%3d%% ", static_cast<int>(f * 100));
  // \r back to column 0, the line, then erase whatever a longer earlier line left behind.
  std::fprintf(stream_, "\r%s%s%s\x1b[K", bar.c_str(), pct, line(done, count, fraction, elapsed, extra).c_str());
  std::fflush(stream_);
  on_screen_ = true;
  ++writes_;
}

void Progress::clear() {
  if (!on_screen_) return;
  std::fputs("\r\x1b[K", stream_);
  std::fflush(stream_);
  on_screen_ = false;
}

void Progress::finish() {
  if (!on_screen_) return;
  std::fputc('\n', stream_);
  std::fflush(stream_);
  on_screen_ = false;
}

double dagger_work_fraction(std::int64_t steps_done, int rounds_done, int rounds, int epochs, int batch_size,
                            std::int64_t initial_samples, std::int64_t samples_now) {
  if (rounds_done >= rounds) return 1.0;
  if (rounds_done <= 0 || batch_size <= 0) return -1.0;  // nothing measured yet: the caller's done/total
  const double growth = static_cast<double>(samples_now - initial_samples) / rounds_done;
  double remaining = 0.0;
  for (int j = rounds_done; j < rounds; ++j) {
    const double samples = static_cast<double>(samples_now) + growth * (j - rounds_done);
    remaining += static_cast<double>(epochs) * std::floor(samples / batch_size);
  }
  const double done = static_cast<double>(steps_done);
  return done + remaining > 0 ? done / (done + remaining) : 1.0;
}

namespace {

ssize_t write_clearing(void* cookie, const char* buf, std::size_t size) {
  static_cast<Progress*>(cookie)->clear();
  const std::size_t n = std::fwrite(buf, 1, size, stdout);
  std::fflush(stdout);
  return static_cast<ssize_t>(n);
}

}  // namespace

std::FILE* progress_aware_stdout(Progress& progress) {
  if (progress.style() != ProgressStyle::bar || !::isatty(::fileno(stdout)) || !::isatty(::fileno(stderr)))
    return stdout;
  cookie_io_functions_t io{};
  io.write = &write_clearing;
  std::FILE* f = ::fopencookie(&progress, "w", io);
  if (f == nullptr) return stdout;
  std::setvbuf(f, nullptr, _IOLBF, 0);
  return f;
}

void close_progress_stdout(std::FILE* stream) {
  if (stream != nullptr && stream != stdout) std::fclose(stream);
}

}  // namespace mimic::learners::cli
