module;
#include <cairo.h>
#include <limits>
#include <string>
#include <vector>
module mimic.learners.plot:draw;
import :chart;

// Module-internal: the cairo drawing helpers shared by the panel renderer (plot-chart.cpp) and
// their definitions (plot-draw.cpp). Not exported; no importer of mimic.learners.plot sees cairo.
namespace mimic::learners::plot {

struct Rgb {
  double r, g, b;
};
// Matplotlib's tab10: distinct on screen and in greyscale print, the palette readers expect.
inline constexpr Rgb kPalette[] = {
    {0.122, 0.467, 0.706}, {1.000, 0.498, 0.055}, {0.173, 0.627, 0.173}, {0.839, 0.153, 0.157}, {0.580, 0.404, 0.741},
    {0.549, 0.337, 0.294}, {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498}, {0.737, 0.741, 0.133}, {0.090, 0.745, 0.812}};
inline constexpr int kPaletteSize = 10;
inline constexpr double kTitleSize = 16, kLabelSize = 14, kTickSize = 12, kLegendSize = 12.5, kCaptionSize = 13.5;
// Panel margins around the plot rectangle (tick labels and axis labels live there).
inline constexpr double kLeft = 80, kRight = 22, kTop = 42, kBottom = 58;

// The source colour for the next fill/stroke.
void set_rgb(cairo_t* cr, Rgb c, double a = 1.0);
// Sans-serif at `size` pixels.
void font(cairo_t* cr, double size, bool bold = false);
// Advance width of `s` in the current font.
double text_width(cairo_t* cr, const std::string& s);
// Draws `s` with its anchor at (x, y): ax/ay 0 = left/top, 0.5 = centre, 1 = right/bottom.
void text(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay);
// Greedy word wrap to `width` pixels in the current font.
std::vector<std::string> wrap(cairo_t* cr, const std::string& s, double width);
// A filled mark of radius ~r at (x, y).
void marker(cairo_t* cr, Marker m, double x, double y, double r);

// A running [lo, hi] of finite values.
struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v);
  [[nodiscard]] bool empty() const { return !(lo <= hi); }
};

// Maps data to pixels inside the plot rectangle.
struct Axes {
  double px0, py0, pw, ph;  // plot rectangle
  double x0, x1, y0, y1;    // data range in axis units (log10 on a log axis)
  bool x_log, y_log;
  [[nodiscard]] double tx(double x) const;
  // A non-positive y on a log axis maps to NaN, which the drawing code treats as a gap.
  [[nodiscard]] double ty(double y) const;
};

// The legend box, in the corner of the plot that covers the fewest data points.
void draw_legend(cairo_t* cr, const Chart& c, const Axes& ax);

}  // namespace mimic::learners::plot
