module;
#include <cairo.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>
module mimic.envs.render;
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;

namespace mimic::envs::render {
namespace {

using registry::EnvFamily;

struct Rgb {
  double r, g, b;
};
// Colours of the original XML models' geoms, so frames look like the Gymnasium renders.
constexpr Rgb kFloor{0.93, 0.93, 0.93};
constexpr Rgb kArena{0.9, 0.4, 0.6};
constexpr Rgb kLink{0.0, 0.4, 0.6};
constexpr Rgb kTip{0.0, 0.8, 0.6};
constexpr Rgb kTarget{0.9, 0.2, 0.2};
constexpr Rgb kWall{0.35, 0.37, 0.42};
constexpr Rgb kBall{0.0, 0.45, 0.85};
constexpr Rgb kText{0.1, 0.1, 0.1};

void set(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// Capsule = a line with round caps; `width` in world units.
void capsule(cairo_t* cr, double x0, double y0, double x1, double y1, double width, Rgb c) {
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_width(cr, width);
  set(cr, c);
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1, y1);
  cairo_stroke(cr);
}

void disc(cairo_t* cr, double x, double y, double r, Rgb c, double alpha = 1.0) {
  set(cr, c, alpha);
  cairo_new_sub_path(cr);
  cairo_arc(cr, x, y, r, 0, 2 * M_PI);
  cairo_fill(cr);
}

void dashed_ring(cairo_t* cr, double x, double y, double r, Rgb c, double unit) {
  const double dash[] = {4 * unit, 3 * unit};
  cairo_save(cr);
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_line_width(cr, 1.5 * unit);
  set(cr, c, 0.8);
  cairo_new_sub_path(cr);
  cairo_arc(cr, x, y, r, 0, 2 * M_PI);
  cairo_stroke(cr);
  cairo_restore(cr);
}

struct View {
  double x0, x1, y0, y1;  // world rectangle shown (y up)
};

}  // namespace

struct Renderer::Impl {
  registry::EnvInfo info;
  EnvSpec spec;
  Image image;
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  std::vector<double> trail;  // (n_points x 2) PointMaze path since the last reset
  double unit = 1.0;          // world units per pixel, for pixel-sized strokes

  ~Impl() {
    if (cr) cairo_destroy(cr);
    if (surface) cairo_surface_destroy(surface);
  }

  View view() const {
    switch (info.family) {
      case EnvFamily::reacher:
        return {-0.36, 0.36, -0.36, 0.36};
      case EnvFamily::inverted_pendulum:
        return {-1.45, 1.45, -1.1, 1.8};
      case EnvFamily::point_maze: {
        const double w = info.maze.cols * info.maze.scale, h = info.maze.rows * info.maze.scale;
        return {-w / 2, w / 2, -h / 2, h / 2};
      }
    }
    return {-1, 1, -1, 1};
  }

  // World -> pixels: the view rectangle fits the image (aspect kept, centred), y up, with a
  // band at the top for the text line.
  void set_world_transform() {
    const View v = view();
    const double band = 26.0;
    const double sx = image.width / (v.x1 - v.x0), sy = (image.height - band) / (v.y1 - v.y0);
    const double s = std::min(sx, sy);
    unit = 1.0 / s;
    cairo_identity_matrix(cr);
    cairo_translate(cr, image.width / 2.0, band + (image.height - band) / 2.0);
    cairo_scale(cr, s, -s);
    cairo_translate(cr, -(v.x0 + v.x1) / 2, -(v.y0 + v.y1) / 2);
  }

  void draw_reacher(const double* qpos) {
    for (const double s : {-1.0, 1.0}) {
      capsule(cr, -0.3, 0.3 * s, 0.3, 0.3 * s, 0.04, kArena);
      capsule(cr, 0.3 * s, -0.3, 0.3 * s, 0.3, 0.04, kArena);
    }
    const double tx = qpos[2], ty = qpos[3];
    dashed_ring(cr, tx, ty, 0.1, kTarget, unit);  // the course success radius
    disc(cr, tx, ty, 0.009, kTarget);
    const double a0 = qpos[0], a1 = qpos[0] + qpos[1];
    const double x1 = 0.1 * std::cos(a0), y1 = 0.1 * std::sin(a0);
    capsule(cr, 0, 0, x1, y1, 0.02, kLink);
    capsule(cr, x1, y1, x1 + 0.1 * std::cos(a1), y1 + 0.1 * std::sin(a1), 0.02, kLink);
    disc(cr, 0, 0, 0.011, kArena);
    disc(cr, x1 + 0.11 * std::cos(a1), y1 + 0.11 * std::sin(a1), 0.01, kTip);
  }

  // Seen from the side (x right, z up): the rail, the slider limits, the cart and the pole.
  void draw_pendulum(const double* qpos) {
    const double x = qpos[0], th = qpos[1];
    capsule(cr, -1.0, 0, 1.0, 0, 0.02, {0.6, 0.6, 0.6});
    for (const double s : {-1.0, 1.0}) capsule(cr, s * 1.0, -0.12, s * 1.0, 0.12, 0.02, kArena);
    // The |theta| <= 0.2 band in which the episode survives.
    cairo_save(cr);
    cairo_set_line_width(cr, unit);
    set(cr, kTarget, 0.5);
    for (const double s : {-0.2, 0.2}) {
      cairo_move_to(cr, x, 0);
      cairo_line_to(cr, x + 0.7 * std::sin(s), 0.7 * std::cos(s));
    }
    cairo_stroke(cr);
    cairo_restore(cr);
    capsule(cr, x - 0.1, 0, x + 0.1, 0, 0.2, kLink);
    // Pole fromto (0,0,0)-(0.001,0,0.6) rotated about +y by theta (theta > 0 tips toward +x).
    const double px = x + 0.001 * std::cos(th) + 0.6 * std::sin(th);
    const double pz = 0.6 * std::cos(th) - 0.001 * std::sin(th);
    capsule(cr, x, 0, px, pz, 0.098, {0.7, 0.7, 0.0});
    disc(cr, x, 0, 0.03, kArena);
  }

  void draw_maze(const double* qpos, const double* goal) {
    const registry::MazeLayout& m = info.maze;
    set(cr, kWall);
    for (int i = 0; i < m.rows; ++i) {
      for (int j = 0; j < m.cols; ++j) {
        if (!m.walls[static_cast<std::size_t>(i * m.cols + j)]) continue;
        const double x = (j + 0.5) * m.scale - m.cols * m.scale / 2, y = m.rows * m.scale / 2 - (i + 0.5) * m.scale;
        // A hairline overlap so neighbouring wall cells merge without seams.
        cairo_rectangle(cr, x - m.scale / 2 - unit / 2, y - m.scale / 2 - unit / 2, m.scale + unit, m.scale + unit);
      }
    }
    cairo_fill(cr);
    if (goal) {
      dashed_ring(cr, goal[0], goal[1], 0.45, kTarget, unit);  // success radius
      disc(cr, goal[0], goal[1], 0.1, kTarget);
    }
    if (trail.size() >= 4) {
      cairo_save(cr);
      cairo_set_line_width(cr, 2 * unit);
      cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
      set(cr, kBall, 0.45);
      cairo_move_to(cr, trail[0], trail[1]);
      for (std::size_t k = 2; k + 1 < trail.size(); k += 2) cairo_line_to(cr, trail[k], trail[k + 1]);
      cairo_stroke(cr);
      cairo_restore(cr);
    }
    disc(cr, qpos[0], qpos[1], 0.1, kBall);
  }

  void draw_text(const Overlay& o, double distance) {
    cairo_identity_matrix(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    char line[256];
    // Distance is the goal distance for Reacher and PointMaze; InvertedPendulum has no goal.
    char dist[48] = "";
    if (info.family != EnvFamily::inverted_pendulum) std::snprintf(dist, sizeof dist, "   d %.3f", distance);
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
  const int need_nq = info.family == EnvFamily::reacher ? 4 : 2;
  if (spec.nq < need_nq) {
    return core::make_error(core::ErrorCode::mismatch, "env " + spec.name + " has nq " + std::to_string(spec.nq) +
                                                           ", the renderer needs " + std::to_string(need_nq));
  }
  if (info.family == EnvFamily::point_maze &&
      (info.maze.rows <= 0 || info.maze.cols <= 0 ||
       info.maze.walls.size() != static_cast<std::size_t>(info.maze.rows * info.maze.cols))) {
    return core::make_error(core::ErrorCode::mismatch, "env " + spec.name + " has no maze layout to draw");
  }
  auto impl = std::make_unique<Impl>();
  impl->info = info;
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
  const double* qpos = data.qpos.data() + static_cast<std::size_t>(i) * m.spec.nq;
  cairo_t* cr = m.cr;
  cairo_identity_matrix(cr);
  set(cr, m.info.family == EnvFamily::point_maze ? Rgb{0.97, 0.96, 0.92} : kFloor);
  cairo_paint(cr);
  m.set_world_transform();
  switch (m.info.family) {
    case EnvFamily::reacher:
      m.draw_reacher(qpos);
      break;
    case EnvFamily::inverted_pendulum:
      m.draw_pendulum(qpos);
      break;
    case EnvFamily::point_maze: {
      if (overlay.step == 0) m.trail.clear();
      m.trail.push_back(qpos[0]);
      m.trail.push_back(qpos[1]);
      const double* goal = nullptr;
      if (m.info.goal_offset >= 0 && m.info.goal_offset + 2 <= m.spec.aux_dim) {
        goal = data.aux.data() + static_cast<std::size_t>(i) * m.spec.aux_dim + m.info.goal_offset;
      }
      m.draw_maze(qpos, goal);
      break;
    }
  }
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
