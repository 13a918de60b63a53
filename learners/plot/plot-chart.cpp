module;
#include <cairo.h>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <string>
#include <vector>
module mimic.learners.plot;
import mimic.core;
import mimic.checkpoint;
import :draw;

namespace mimic::learners::plot {
namespace {

core::Expected<void> draw_panel(cairo_t* cr, const Chart& c, double ox, double oy, double w, double h) {
  // Data ranges in axis units (log10 on a log axis), intervals included.
  auto ux = [&](double x) { return c.x_log ? std::log10(x) : x; };
  auto uy = [&](double y) { return c.y_log ? (y > 0 ? std::log10(y) : std::numeric_limits<double>::quiet_NaN()) : y; };
  Range xr, yr;
  for (const auto& s : c.series) {
    for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!std::isfinite(s.y[k]) || !std::isfinite(s.x[k])) continue;
      if (c.x_log && !(s.x[k] > 0)) {
        return core::make_error(core::ErrorCode::invalid_argument,
                                "plot '" + c.title + "': x value " + short_number(s.x[k]) + " on a log axis");
      }
      if (!std::isfinite(uy(s.y[k]))) continue;
      xr.add(ux(s.x[k]));
      yr.add(uy(s.y[k]));
      if (k < s.y_low.size()) yr.add(uy(s.y_low[k]));
      if (k < s.y_high.size()) yr.add(uy(s.y_high[k]));
    }
  }
  const bool no_data = xr.empty();
  if (!c.x_categories.empty()) {
    xr.lo = -0.5;
    xr.hi = static_cast<double>(c.x_categories.size()) - 0.5;
  } else if (no_data) {
    xr = {0.0, 1.0};
  } else if (xr.lo == xr.hi) {
    xr.lo -= c.x_log ? 0.5 : std::max(1.0, std::abs(xr.lo) * 0.1);
    xr.hi += c.x_log ? 0.5 : std::max(1.0, std::abs(xr.hi) * 0.1);
  } else {
    const double pad = (xr.hi - xr.lo) * 0.03;
    xr.lo -= pad;
    xr.hi += pad;
  }
  if (yr.empty()) yr = {0.0, 1.0};
  if (yr.lo == yr.hi) {
    const double pad = c.y_log ? 0.5 : (yr.lo == 0 ? 0.5 : std::abs(yr.lo) * 0.1);
    yr.lo -= pad;
    yr.hi += pad;
  } else {
    const double pad = (yr.hi - yr.lo) * 0.06;
    yr.lo -= pad;
    yr.hi += pad;
  }
  if (c.y_min) yr.lo = c.y_log ? std::log10(*c.y_min) : *c.y_min;
  if (c.y_max) yr.hi = c.y_log ? std::log10(*c.y_max) : *c.y_max;

  Axes ax{ox + kLeft, oy + kTop, w - kLeft - kRight, h - kTop - kBottom, xr.lo, xr.hi, yr.lo, yr.hi, c.x_log, c.y_log};
  // Plot area and grid.
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, ax.px0, ax.py0, ax.pw, ax.ph);
  cairo_fill(cr);
  // Tick values are in data units; ty() maps them.
  std::vector<double> yt =
      c.y_log ? log_ticks(std::pow(10.0, yr.lo), std::pow(10.0, yr.hi)) : nice_ticks(yr.lo, yr.hi, 6);
  auto y_inside = [&](double v) {
    const double u = c.y_log ? std::log10(v) : v;
    return u >= yr.lo - 1e-12 && u <= yr.hi + 1e-12;
  };
  std::vector<double> xt;  // in axis units
  std::vector<std::string> xl;
  if (!c.x_categories.empty()) {
    for (std::size_t i = 0; i < c.x_categories.size(); ++i) {
      xt.push_back(static_cast<double>(i));
      xl.push_back(c.x_categories[i]);
    }
  } else if (c.x_log && c.x_ticks.empty()) {
    for (double v : log_ticks(std::pow(10.0, xr.lo), std::pow(10.0, xr.hi))) {
      xt.push_back(v);
      xl.push_back(short_number(v));
    }
  } else if (!c.x_ticks.empty()) {
    for (double v : c.x_ticks) {
      xt.push_back(v);
      xl.push_back(short_number(v));
    }
  } else {
    xt = nice_ticks(xr.lo, xr.hi, 7);
    const double step = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
    for (double v : xt) xl.push_back(tick_label(v, step));
  }
  cairo_set_line_width(cr, 1);
  cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
  for (double v : yt) {
    if (!y_inside(v)) continue;
    cairo_move_to(cr, ax.px0, std::round(ax.ty(v)) + 0.5);
    cairo_line_to(cr, ax.px0 + ax.pw, std::round(ax.ty(v)) + 0.5);
  }
  for (double v : xt) {
    const double x = c.x_categories.empty() ? ax.tx(v) : ax.px0 + (v - xr.lo) / (xr.hi - xr.lo) * ax.pw;
    cairo_move_to(cr, std::round(x) + 0.5, ax.py0);
    cairo_line_to(cr, std::round(x) + 0.5, ax.py0 + ax.ph);
  }
  cairo_stroke(cr);

  // Series, clipped to the plot area.
  cairo_save(cr);
  cairo_rectangle(cr, ax.px0, ax.py0, ax.pw, ax.ph);
  cairo_clip(cr);
  for (std::size_t i = 0; i < c.series.size(); ++i) {
    const Series& s = c.series[i];
    const Rgb col = kPalette[(s.color >= 0 ? s.color : static_cast<int>(i)) % kPaletteSize];
    const std::size_t n = std::min(s.x.size(), s.y.size());
    auto px = [&](std::size_t k) {
      return s.dx + (c.x_categories.empty() ? ax.tx(s.x[k]) : ax.px0 + (s.x[k] - xr.lo) / (xr.hi - xr.lo) * ax.pw);
    };
    const bool has_iv = s.y_low.size() >= n && s.y_high.size() >= n && n > 0;
    if (has_iv && s.band) {
      set_rgb(cr, col, 0.18);
      bool open = false;
      std::size_t start = 0;
      for (std::size_t k = 0; k <= n; ++k) {
        const bool ok = k < n && std::isfinite(ax.ty(s.y_low[k])) && std::isfinite(ax.ty(s.y_high[k]));
        if (ok && !open) {
          open = true;
          start = k;
        }
        if (!ok && open) {
          cairo_move_to(cr, px(start), ax.ty(s.y_high[start]));
          for (std::size_t j = start + 1; j < k; ++j) cairo_line_to(cr, px(j), ax.ty(s.y_high[j]));
          for (std::size_t j = k; j-- > start;) cairo_line_to(cr, px(j), ax.ty(s.y_low[j]));
          cairo_close_path(cr);
          cairo_fill(cr);
          open = false;
        }
      }
    } else if (has_iv) {
      set_rgb(cr, col, s.opacity);
      cairo_set_line_width(cr, 1.6);
      for (std::size_t k = 0; k < n; ++k) {
        if (!std::isfinite(ax.ty(s.y_low[k])) || !std::isfinite(ax.ty(s.y_high[k]))) continue;
        const double x = px(k), a = ax.ty(s.y_low[k]), b = ax.ty(s.y_high[k]);
        cairo_move_to(cr, x, a);
        cairo_line_to(cr, x, b);
        cairo_move_to(cr, x - 5, a);
        cairo_line_to(cr, x + 5, a);
        cairo_move_to(cr, x - 5, b);
        cairo_line_to(cr, x + 5, b);
      }
      cairo_stroke(cr);
    }
    if (s.line) {
      set_rgb(cr, col, s.opacity);
      cairo_set_line_width(cr, 2.2);
      cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
      if (s.dashed) {
        const double d[] = {6, 4};
        cairo_set_dash(cr, d, 2, 0);
      }
      bool pen = false;
      for (std::size_t k = 0; k < n; ++k) {
        if (!std::isfinite(ax.ty(s.y[k])) || !std::isfinite(s.x[k])) {
          pen = false;
          continue;
        }
        if (pen)
          cairo_line_to(cr, px(k), ax.ty(s.y[k]));
        else
          cairo_move_to(cr, px(k), ax.ty(s.y[k]));
        pen = true;
      }
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    if (s.marker != Marker::none) {
      set_rgb(cr, col, s.opacity);
      for (std::size_t k = 0; k < n; ++k) {
        if (std::isfinite(ax.ty(s.y[k])) && std::isfinite(s.x[k])) marker(cr, s.marker, px(k), ax.ty(s.y[k]), 4.2);
      }
    }
  }
  cairo_restore(cr);

  // Frame, ticks and their labels.
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
  cairo_set_line_width(cr, 1.2);
  cairo_rectangle(cr, std::round(ax.px0) + 0.5, std::round(ax.py0) + 0.5, std::round(ax.pw), std::round(ax.ph));
  cairo_stroke(cr);
  font(cr, kTickSize);
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double v : yt) {
    if (!y_inside(v)) continue;
    const double y = ax.ty(v);
    cairo_move_to(cr, ax.px0 - 5, y);
    cairo_line_to(cr, ax.px0, y);
    cairo_stroke(cr);
    text(cr, c.y_log ? short_number(v) : tick_label(v, ystep), ax.px0 - 8, y, 1, 0.5);
  }
  double last_right = -1e9;
  for (std::size_t i = 0; i < xt.size(); ++i) {
    const double x = c.x_categories.empty() ? ax.tx(xt[i]) : ax.px0 + (xt[i] - xr.lo) / (xr.hi - xr.lo) * ax.pw;
    if (x < ax.px0 - 1 || x > ax.px0 + ax.pw + 1) continue;
    cairo_move_to(cr, x, ax.py0 + ax.ph);
    cairo_line_to(cr, x, ax.py0 + ax.ph + 5);
    cairo_stroke(cr);
    const double tw = text_width(cr, xl[i]);
    if (x - tw / 2 < last_right + 6) continue;  // skip a label that would overlap its neighbour
    text(cr, xl[i], x, ax.py0 + ax.ph + 9, 0.5, 0);
    last_right = x + tw / 2;
  }
  // Title and axis labels.
  cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
  font(cr, kTitleSize, true);
  text(cr, c.title, ax.px0 + ax.pw / 2, oy + 14, 0.5, 0);
  font(cr, kLabelSize);
  text(cr, c.x_label, ax.px0 + ax.pw / 2, oy + h - 20, 0.5, 0);
  cairo_save(cr);
  cairo_translate(cr, ox + 18, ax.py0 + ax.ph / 2);
  cairo_rotate(cr, -M_PI / 2);
  text(cr, c.y_label, 0, 0, 0.5, 0.5);
  cairo_restore(cr);
  if (!c.note.empty() || no_data) {
    font(cr, 11.5);
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
    text(cr, no_data ? "no data" + (c.note.empty() ? std::string() : " — " + c.note) : c.note, ax.px0 + 8, ax.py0 + 8,
         0, 0);
  }
  if (!no_data) draw_legend(cr, c, ax);
  return {};
}

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::byte>*>(closure);
  const auto* b = reinterpret_cast<const std::byte*>(data);
  out->insert(out->end(), b, b + length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

core::Expected<void> write_png(const std::string& path, const Figure& f) {
  if (f.panels.empty()) return core::make_error(core::ErrorCode::invalid_argument, "plot " + path + ": no panels");
  const int width = f.panel_width * static_cast<int>(f.panels.size());
  // Caption height depends on how many lines it wraps into: measure on a scratch surface.
  std::vector<std::string> caption_lines;
  {
    cairo_surface_t* probe = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 8, 8);
    cairo_t* cr = cairo_create(probe);
    font(cr, kCaptionSize);
    if (!f.caption.empty()) caption_lines = wrap(cr, f.caption, width - 2 * kLeft);
    cairo_destroy(cr);
    cairo_surface_destroy(probe);
  }
  const double line_h = kCaptionSize * 1.4;
  const int caption_h =
      caption_lines.empty() ? 0 : static_cast<int>(std::ceil(line_h * static_cast<double>(caption_lines.size()) + 16));
  const int height = f.panel_height + caption_h;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 0.97, 0.97, 0.97);
  cairo_paint(cr);
  core::Expected<void> status;
  for (std::size_t i = 0; i < f.panels.size() && status; ++i) {
    status = draw_panel(cr, f.panels[i], static_cast<double>(i) * f.panel_width, 0, f.panel_width, f.panel_height);
  }
  if (status && !caption_lines.empty()) {
    font(cr, kCaptionSize);
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    for (std::size_t i = 0; i < caption_lines.size(); ++i) {
      text(cr, caption_lines[i], width / 2.0, f.panel_height + 4 + line_h * static_cast<double>(i), 0.5, 0);
    }
  }
  std::vector<std::byte> png;
  if (status) {
    cairo_surface_flush(surface);
    if (cairo_surface_write_to_png_stream(surface, append_bytes, &png) != CAIRO_STATUS_SUCCESS) {
      status = core::make_error(core::ErrorCode::io, "plot " + path + ": cairo could not encode the PNG");
    }
  }
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  if (!status) return status;
  if (auto ok = checkpoint::write_file_atomic(path, png); !ok) return ok.error().with_context("plot " + path);
  return {};
}

}  // namespace mimic::learners::plot
