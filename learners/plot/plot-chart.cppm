module;
#include <optional>
#include <string>
#include <vector>
export module mimic.learners.plot:chart;
import mimic.core;

export namespace mimic::learners::plot {

/// The mark drawn at each data point of a series.
enum class Marker { none, circle, square, diamond, triangle };

/// One curve. NaN y values leave a gap in the line. With y_low/y_high the interval at each point is
/// drawn as an error bar (or a shaded band when `band`).
struct Series {
  std::string label;           // legend text ("" = not in the legend)
  std::vector<double> x;       // (n)
  std::vector<double> y;       // (n)
  std::vector<double> y_low;   // (n) or empty
  std::vector<double> y_high;  // (n) or empty
  bool line = true;            // connect the points
  Marker marker = Marker::none;
  bool band = false;  // intervals as a translucent band instead of error bars
  int color = -1;     // palette index (-1 = the series' position in the chart)
  bool dashed = false;
  double opacity = 1.0;  // of lines, markers and error bars
  double dx = 0.0;       // horizontal pixel offset (points beside another series' bars)
};

/// One panel: axes with ticks and labels, a title, the series and a legend.
struct Chart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  std::optional<double> y_min;  // fixed y range ends (default: the data's, padded)
  std::optional<double> y_max;
  bool x_log = false;                     // log10 x axis (all x must be positive)
  bool y_log = false;                     // log10 y axis (non-positive y values are left out)
  std::vector<std::string> x_categories;  // non-empty: x values are indices 0..k−1 named by these
  std::vector<double> x_ticks;            // explicit x tick positions in data units (empty = automatic)
  std::string note;                       // small grey text in the plot area's top-left corner
};

/// A PNG: panels side by side, an optional caption (wrapped) underneath.
struct Figure {
  std::vector<Chart> panels;  // (n_panels) left to right
  std::string caption;
  int panel_width = 760;  // pixels per panel
  int panel_height = 480;
};

/// Renders `figure` and writes it to `path` atomically (a reader never sees a partial PNG).
/// Errors: no panels, a non-positive x on a log axis, or the write failing (naming the path).
core::Expected<void> write_png(const std::string& path, const Figure& figure);

/// "Nice" tick positions (1, 2, 2.5, 5 × 10^k steps) covering [lo, hi] with about `target` ticks.
std::vector<double> nice_ticks(double lo, double hi, int target);

/// Tick positions for a log10 axis over [lo, hi] (lo > 0): the powers of ten inside, plus 2 and 5
/// multiples when the range spans fewer than three decades.
std::vector<double> log_ticks(double lo, double hi);

/// The text of a tick at `value` on an axis with tick spacing `step`: enough decimals to tell
/// neighbours apart, scientific notation for very large or small magnitudes, "0" for ±0.
std::string tick_label(double value, double step);

/// A shortest round-trip spelling of `value` for legends and captions ("0.001", "1e-05", "200").
std::string short_number(double value);

}  // namespace mimic::learners::plot
