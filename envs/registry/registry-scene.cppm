module;
#include <memory>
#include <span>
export module mimic.envs.registry:scene;
import mimic.core;
import mimic.envs.api;

// An env's drawing hook. The renderer (mimic.envs.render) owns the image, the text line and the
// drawing library (cairo); it asks the env's Scene what world rectangle to show and lets it draw
// the state with the Canvas primitives below. So an env folder draws itself without linking
// cairo, and the renderer has no per-env code.
export namespace mimic::envs::registry {

/// An RGB colour, components in [0, 1].
struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};

/// The world rectangle a scene shows, y up; the renderer fits it to the frame with the aspect kept.
struct View {
  double x0 = -1.0, x1 = 1.0, y0 = -1.0, y1 = 1.0;
};

/// Drawing primitives in world units (y up). `unit()` is one pixel in world units, for strokes
/// that should look the same at every frame size.
class Canvas {
 public:
  virtual ~Canvas() = default;
  /// World units per pixel.
  [[nodiscard]] virtual double unit() const = 0;
  /// A segment of width `width` with round caps (a capsule seen from above or the side).
  virtual void capsule(double x0, double y0, double x1, double y1, double width, Rgb colour) = 0;
  /// A filled disc.
  virtual void disc(double x, double y, double radius, Rgb colour) = 0;
  /// A dashed circle, 1.5 px wide (a success radius).
  virtual void dashed_ring(double x, double y, double radius, Rgb colour) = 0;
  /// Axis-aligned rectangles (x, y of the lower-left corner, width, height; 4 numbers each),
  /// filled as one shape so that touching rectangles merge without seams.
  virtual void fill_rects(std::span<const double> xywh, Rgb colour) = 0;
  /// Separate segments (x0, y0, x1, y1; 4 numbers each) with round caps, stroked together.
  virtual void segments(std::span<const double> xyxy, double width, Rgb colour, double alpha) = 0;
  /// One open path through (x, y) points with round joins.
  virtual void polyline(std::span<const double> xy, double width, Rgb colour, double alpha) = 0;
};

/// How one env draws its state. The renderer makes one Scene per video (EnvInfo::make_scene), so a
/// scene may keep what it needs between frames, such as the path the agent took.
class Scene {
 public:
  virtual ~Scene() = default;
  /// An error when `spec` (the env actually built, e.g. with other options) has a state layout
  /// this scene cannot draw; checked once when the renderer is made.
  [[nodiscard]] virtual core::Expected<void> check(const EnvSpec& spec) const = 0;
  /// The world rectangle to show.
  [[nodiscard]] virtual View view() const = 0;
  /// The colour behind the drawing.
  [[nodiscard]] virtual Rgb background() const { return {0.93, 0.93, 0.93}; }
  /// Whether the text line shows EnvData::distance (false for an env without a goal).
  [[nodiscard]] virtual bool shows_distance() const { return true; }
  /// Draws env `i` of `data`; `step` is the step since its reset (0 starts a new episode).
  virtual void draw(Canvas& canvas, const EnvSpec& spec, const EnvData& data, int i, int step) = 0;
};

}  // namespace mimic::envs::registry
