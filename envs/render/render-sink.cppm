module;
#include <memory>
#include <string>
#include <string_view>
export module mimic.envs.render:sink;
import :draw;
import mimic.core;

export namespace mimic::envs::render {

/// What a frame sink writes.
enum class VideoFormat {
  mp4,         // H.264 (libx264), yuv420p, via the ffmpeg binary
  gif,         // palette-optimised GIF via the ffmpeg binary
  png_frames,  // frame_000000.png, ... in a directory, via cairo's PNG writer
};

/// The format for an output path: "*.mp4", "*.gif", or a directory ("frames/", or an existing
/// directory) for PNG frames. Anything else is bad input naming the valid choices.
core::Expected<VideoFormat> format_for_path(std::string_view path);

/// Streams frames to a video file or a directory. For video, the ffmpeg binary is spawned with
/// raw RGB frames on its stdin; finish() closes the pipe and checks ffmpeg's exit status.
class FrameSink {
 public:
  /// Starts writing to `destination` (a file for video, an existing directory for PNG frames)
  /// at `fps` frames per second.
  static core::Expected<FrameSink> open(const std::string& destination, VideoFormat format, int width, int height,
                                        int fps);
  FrameSink(FrameSink&&) noexcept;
  FrameSink& operator=(FrameSink&&) noexcept;
  ~FrameSink();  // an unfinished video process is stopped and its output left for the caller to discard

  /// Appends one frame (its size must be the sink's).
  core::Expected<void> write(const Image& frame);
  /// Flushes and completes the output; the error carries ffmpeg's own message when it failed.
  core::Expected<void> finish();
  /// Frames written so far.
  [[nodiscard]] int frames() const;

 private:
  struct Impl;
  explicit FrameSink(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// True when an `ffmpeg` binary is on PATH (video output needs it; PNG frames do not).
bool have_ffmpeg();

}  // namespace mimic::envs::render
