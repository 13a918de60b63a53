module;
#include <cairo.h>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>
module mimic.learners.plot;
import :draw;

namespace mimic::learners::plot {

void set_rgb(cairo_t* cr, Rgb c, double a) { cairo_set_source_rgba(cr, c.r, c.g, c.b, a); }

void font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double text_width(cairo_t* cr, const std::string& s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

void text(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double h = fe.ascent * 0.78;  // cap height, so centred text sits visually centred
  cairo_move_to(cr, x - ax * e.x_advance, y + (1 - ay) * h);
  cairo_show_text(cr, s.c_str());
}

std::vector<std::string> wrap(cairo_t* cr, const std::string& s, double width) {
  std::vector<std::string> lines;
  std::string line, word;
  auto flush_word = [&] {
    if (word.empty()) return;
    const std::string trial = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(cr, trial) > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = trial;
    }
    word.clear();
  };
  for (char c : s) {
    if (c == ' ' || c == '\n') {
      flush_word();
      if (c == '\n') {
        lines.push_back(line);
        line.clear();
      }
    } else {
      word += c;
    }
  }
  flush_word();
  if (!line.empty()) lines.push_back(line);
  return lines;
}

void marker(cairo_t* cr, Marker m, double x, double y, double r) {
  switch (m) {
    case Marker::none:
      return;
    case Marker::circle:
      cairo_new_sub_path(cr);
      cairo_arc(cr, x, y, r, 0, 2 * M_PI);
      break;
    case Marker::square:
      cairo_rectangle(cr, x - r * 0.9, y - r * 0.9, r * 1.8, r * 1.8);
      break;
    case Marker::diamond:
      cairo_move_to(cr, x, y - r * 1.3);
      cairo_line_to(cr, x + r * 1.1, y);
      cairo_line_to(cr, x, y + r * 1.3);
      cairo_line_to(cr, x - r * 1.1, y);
      cairo_close_path(cr);
      break;
    case Marker::triangle:
      cairo_move_to(cr, x, y - r * 1.3);
      cairo_line_to(cr, x + r * 1.2, y + r * 0.9);
      cairo_line_to(cr, x - r * 1.2, y + r * 0.9);
      cairo_close_path(cr);
      break;
  }
  cairo_fill(cr);
}

void Range::add(double v) {
  if (!std::isfinite(v)) return;
  lo = std::min(lo, v);
  hi = std::max(hi, v);
}

double Axes::tx(double x) const {
  const double u = x_log ? std::log10(x) : x;
  return px0 + (u - x0) / (x1 - x0) * pw;
}

double Axes::ty(double y) const {
  const double u = y_log ? (y > 0 ? std::log10(y) : std::numeric_limits<double>::quiet_NaN()) : y;
  return py0 + ph - (u - y0) / (y1 - y0) * ph;
}

void draw_legend(cairo_t* cr, const Chart& c, const Axes& ax) {
  std::vector<int> shown;
  for (std::size_t i = 0; i < c.series.size(); ++i)
    if (!c.series[i].label.empty()) shown.push_back(static_cast<int>(i));
  if (shown.empty()) return;
  font(cr, kLegendSize);
  double w = 0;
  for (int i : shown) w = std::max(w, text_width(cr, c.series[i].label));
  const double row = kLegendSize * 1.45, sw = 26, pad = 8;
  const double bw = w + sw + 3 * pad, bh = row * static_cast<double>(shown.size()) + pad;
  // The corner covering the fewest data points keeps the curves visible.
  double best_x = ax.px0 + ax.pw - bw - 8, best_y = ax.py0 + 8;
  int best = std::numeric_limits<int>::max();
  for (int corner = 0; corner < 4; ++corner) {
    const double bx = (corner % 2 == 0) ? ax.px0 + ax.pw - bw - 8 : ax.px0 + 8;
    const double by = (corner < 2) ? ax.py0 + 8 : ax.py0 + ax.ph - bh - 8;
    int hits = 0;
    for (const auto& s : c.series) {
      for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
        if (!std::isfinite(s.x[k]) || !std::isfinite(ax.ty(s.y[k])) || (c.x_log && !(s.x[k] > 0))) continue;
        const double x = ax.tx(s.x[k]), y = ax.ty(s.y[k]);
        if (x >= bx - 4 && x <= bx + bw + 4 && y >= by - 4 && y <= by + bh + 4) ++hits;
      }
    }
    if (hits < best) {
      best = hits;
      best_x = bx;
      best_y = by;
    }
  }
  cairo_rectangle(cr, best_x, best_y, bw, bh);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
  for (std::size_t r = 0; r < shown.size(); ++r) {
    const Series& s = c.series[shown[r]];
    const Rgb col = kPalette[(s.color >= 0 ? s.color : shown[r]) % kPaletteSize];
    const double cy = best_y + pad / 2 + row * (static_cast<double>(r) + 0.5);
    const double lx = best_x + pad;
    set_rgb(cr, col, s.opacity);
    if (s.line) {
      cairo_set_line_width(cr, 2.2);
      if (s.dashed) {
        const double d[] = {6, 4};
        cairo_set_dash(cr, d, 2, 0);
      }
      cairo_move_to(cr, lx, cy);
      cairo_line_to(cr, lx + sw, cy);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    marker(cr, s.marker, lx + sw / 2, cy, 4.2);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, s.label, lx + sw + pad, cy, 0, 0.5);
  }
}

}  // namespace mimic::learners::plot
