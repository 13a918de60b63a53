module;
#include <cstdint>
#include <memory>
#include <string>
#include <vector>
export module mimic.envs.render:draw;
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;

export namespace mimic::envs::render {

/// An 8-bit RGB image, row-major, top row first.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // (height x width x 3)
};

/// Text drawn over a frame (episode bookkeeping; all optional).
struct Overlay {
  int episode = 0;              // 0-based; shown 1-based
  int step = 0;                 // steps since reset; 0 starts a new path trace
  double episode_return = 0.0;  // sum of rewards so far
  bool success = false;         // the course success criterion at this state
};

/// Draws one env's state into an RGB image with the env's own drawing hook (EnvInfo::make_scene:
/// Reacher's arm seen from above, InvertedPendulum's cart from the side, PointMaze's walls and
/// path, ...), below a text line with the episode's bookkeeping.
class Renderer {
 public:
  /// A renderer for env `info` built as `spec` (the Scene checks the state layout). Width and
  /// height must be even (yuv420p video) and at least 64; an env without make_scene is an error.
  static core::Expected<Renderer> create(const registry::EnvInfo& info, const EnvSpec& spec, int width, int height);
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  ~Renderer();

  /// Draws env `i` of `data` and returns the frame (valid until the next draw).
  const Image& draw(const EnvData& data, int i, const Overlay& overlay = {});
  /// The last frame drawn.
  [[nodiscard]] const Image& image() const;
  /// Writes the last frame as a PNG (cairo's writer); the error names `path` and the cause.
  core::Expected<void> write_png(const std::string& path) const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::envs::render
