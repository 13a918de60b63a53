module;
#include <cairo.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>
module mimic.envs.render;
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;

namespace mimic::envs::render {
namespace {

using registry::Rgb;
using registry::View;

constexpr Rgb kText{0.1, 0.1, 0.1};

void set(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// The Canvas on a cairo context whose user space is the scene's world (y up).
class CairoCanvas final : public registry::Canvas {
 public:
  CairoCanvas(cairo_t* cr, double unit) : cr_(cr), unit_(unit) {}

  [[nodiscard]] double unit() const override { return unit_; }

  void capsule(double x0, double y0, double x1, double y1, double width, Rgb c) override {
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_width(cr_, width);
    set(cr_, c);
    cairo_move_to(cr_, x0, y0);
    cairo_line_to(cr_, x1, y1);
    cairo_stroke(cr_);
  }

  void disc(double x, double y, double r, Rgb c) override {
    set(cr_, c);
    cairo_new_sub_path(cr_);
    cairo_arc(cr_, x, y, r, 0, 2 * M_PI);
    cairo_fill(cr_);
  }

  void dashed_ring(double x, double y, double r, Rgb c) override {
    const double dash[] = {4 * unit_, 3 * unit_};
    cairo_save(cr_);
    cairo_set_dash(cr_, dash, 2, 0);
    cairo_set_line_width(cr_, 1.5 * unit_);
    set(cr_, c, 0.8);
    cairo_new_sub_path(cr_);
    cairo_arc(cr_, x, y, r, 0, 2 * M_PI);
    cairo_stroke(cr_);
    cairo_restore(cr_);
  }

  void fill_rects(std::span<const double> xywh, Rgb c) override {
    set(cr_, c);
    for (std::size_t k = 0; k + 3 < xywh.size(); k += 4)
      cairo_rectangle(cr_, xywh[k], xywh[k + 1], xywh[k + 2], xywh[k + 3]);
    cairo_fill(cr_);
  }

  void segments(std::span<const double> xyxy, double width, Rgb c, double alpha) override {
    cairo_save(cr_);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_width(cr_, width);
    set(cr_, c, alpha);
    for (std::size_t k = 0; k + 3 < xyxy.size(); k += 4) {
      cairo_move_to(cr_, xyxy[k], xyxy[k + 1]);
      cairo_line_to(cr_, xyxy[k + 2], xyxy[k + 3]);
    }
    cairo_stroke(cr_);
    cairo_restore(cr_);
  }

  void polyline(std::span<const double> xy, double width, Rgb c, double alpha) override {
    if (xy.size() < 4) return;
    cairo_save(cr_);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_BUTT);
    cairo_set_line_width(cr_, width);
    cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
    set(cr_, c, alpha);
    cairo_move_to(cr_, xy[0], xy[1]);
    for (std::size_t k = 2; k + 1 < xy.size(); k += 2) cairo_line_to(cr_, xy[k], xy[k + 1]);
    cairo_stroke(cr_);
    cairo_restore(cr_);
  }

 private:
  cairo_t* cr_;
  double unit_;
};

}  // namespace

struct Renderer::Impl {
  std::unique_ptr<registry::Scene> scene;
  EnvSpec spec;
  Image image;
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  double unit = 1.0;  // world units per pixel, for pixel-sized strokes

  ~Impl() {
    if (cr) cairo_destroy(cr);
    if (surface) cairo_surface_destroy(surface);
  }

  // World -> pixels: the view rectangle fits the image (aspect kept, centred), y up, with a
  // band at the top for the text line.
  void set_world_transform() {
    const View v = scene->view();
    const double band = 26.0;
    const double sx = image.width / (v.x1 - v.x0), sy = (image.height - band) / (v.y1 - v.y0);
    const double s = std::min(sx, sy);
    unit = 1.0 / s;
    cairo_identity_matrix(cr);
    cairo_translate(cr, image.width / 2.0, band + (image.height - band) / 2.0);
    cairo_scale(cr, s, -s);
    cairo_translate(cr, -(v.x0 + v.x1) / 2, -(v.y0 + v.y1) / 2);
  }

  void draw_text(const Overlay& o, double distance) {
    cairo_identity_matrix(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    char line[256];
    // The goal distance, for envs that have a goal.
    char dist[48] = "";
    if (scene->shows_distance()) std::snprintf(dist, sizeof dist, "   d %.3f", distance);
    std::snprintf(line, sizeof line, "%s   ep %d   t %d   R %.3f%s%s", spec.name.c_str(), o.episode + 1, o.step,
                  o.episode_return, dist, o.success ? "   success" : "");
    set(cr, o.success ? Rgb{0.0, 0.5, 0.2} : kText);
    cairo_move_to(cr, 8, 18);
    cairo_show_text(cr, line);
  }

  void copy_out() {
    cairo_surface_flush(surface);
    const unsigned char* px = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    for (int y = 0; y < image.height; ++y) {
      const auto* row = reinterpret_cast<const std::uint32_t*>(px + static_cast<std::ptrdiff_t>(y) * stride);
      std::uint8_t* out = image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3;
      for (int x = 0; x < image.width; ++x) {
        // CAIRO_FORMAT_RGB24: native-endian 0x00RRGGBB words.
        out[3 * x] = static_cast<std::uint8_t>(row[x] >> 16);
        out[3 * x + 1] = static_cast<std::uint8_t>(row[x] >> 8);
        out[3 * x + 2] = static_cast<std::uint8_t>(row[x]);
      }
    }
  }
};

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

core::Expected<Renderer> Renderer::create(const registry::EnvInfo& info, const EnvSpec& spec, int width, int height) {
  if (width < 64 || height < 64 || width % 2 || height % 2 || width > 8192 || height > 8192) {
    return core::make_error(
        core::ErrorCode::invalid_argument,
        "frame size " + std::to_string(width) + "x" + std::to_string(height) + " must be even and between 64 and 8192");
  }
  if (!info.make_scene) {
    return core::make_error(core::ErrorCode::unsupported, "env " + spec.name + " has no drawing");
  }
  auto scene = info.make_scene();
  if (auto ok = scene->check(spec); !ok) return ok.error();
  auto impl = std::make_unique<Impl>();
  impl->scene = std::move(scene);
  impl->spec = spec;
  impl->image.width = width;
  impl->image.height = height;
  impl->image.rgb.assign(static_cast<std::size_t>(width) * height * 3, 0);
  impl->surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  if (cairo_surface_status(impl->surface) != CAIRO_STATUS_SUCCESS) {
    return core::make_error(core::ErrorCode::io,
                            std::string("cairo: ") + cairo_status_to_string(cairo_surface_status(impl->surface)));
  }
  impl->cr = cairo_create(impl->surface);
  cairo_set_antialias(impl->cr, CAIRO_ANTIALIAS_BEST);
  return Renderer(std::move(impl));
}

const Image& Renderer::draw(const EnvData& data, int i, const Overlay& overlay) {
  Impl& m = *impl_;
  core::check(i >= 0 && i < data.n_envs, "Renderer::draw: env index out of range");
  cairo_t* cr = m.cr;
  cairo_identity_matrix(cr);
  set(cr, m.scene->background());
  cairo_paint(cr);
  m.set_world_transform();
  CairoCanvas canvas(cr, m.unit);
  m.scene->draw(canvas, m.spec, data, i, overlay.step);
  m.draw_text(overlay, data.distance[static_cast<std::size_t>(i)]);
  m.copy_out();
  return m.image;
}

const Image& Renderer::image() const { return impl_->image; }

core::Expected<void> Renderer::write_png(const std::string& path) const {
  const cairo_status_t status = cairo_surface_write_to_png(impl_->surface, path.c_str());
  if (status != CAIRO_STATUS_SUCCESS) {
    return core::make_error(core::ErrorCode::io, std::string("cannot write PNG: ") + cairo_status_to_string(status))
        .with_context(path);
  }
  return {};
}

}  // namespace mimic::envs::render
