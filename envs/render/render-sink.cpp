module;
#include <cairo.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
module mimic.envs.render;
import mimic.core;

namespace mimic::envs::render {
namespace {

core::Error sink_error(const std::string& path, std::string what) {
  return core::make_error(core::ErrorCode::io, std::move(what)).with_context(path);
}

bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  const auto nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

}  // namespace

core::Expected<VideoFormat> format_for_path(std::string_view path) {
  if (ends_with(path, ".mp4")) return VideoFormat::mp4;
  if (ends_with(path, ".gif")) return VideoFormat::gif;
  std::error_code ec;
  if (ends_with(path, "/") || std::filesystem::is_directory(std::string(path), ec)) return VideoFormat::png_frames;
  return core::make_error(
      core::ErrorCode::invalid_argument,
      "out " + std::string(path) +
          ": unknown output kind; valid: a .mp4 file, a .gif file, or a directory ending in / for PNG frames");
}

struct FrameSink::Impl {
  std::string destination;
  VideoFormat format = VideoFormat::mp4;
  int width = 0, height = 0, frames = 0;
  pid_t pid = -1;
  int pipe_fd = -1;
  std::string log_path;  // ffmpeg's stderr
  void (*old_sigpipe)(int) = SIG_DFL;

  ~Impl() {
    if (pipe_fd >= 0) ::close(pipe_fd);
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      int status = 0;
      ::waitpid(pid, &status, 0);
      std::signal(SIGPIPE, old_sigpipe);
    }
    if (!log_path.empty()) ::unlink(log_path.c_str());
  }

  std::string ffmpeg_log() const {
    std::string text;
    if (std::FILE* f = std::fopen(log_path.c_str(), "rb")) {
      char buf[4096];
      std::size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
      std::fclose(f);
    }
    return last_line(text);
  }
};

FrameSink::FrameSink(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FrameSink::FrameSink(FrameSink&&) noexcept = default;
FrameSink& FrameSink::operator=(FrameSink&&) noexcept = default;
FrameSink::~FrameSink() = default;

int FrameSink::frames() const { return impl_->frames; }

bool have_ffmpeg() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!dir.empty() && ::access((dir + "/ffmpeg").c_str(), X_OK) == 0) return true;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return false;
}

core::Expected<FrameSink> FrameSink::open(const std::string& destination, VideoFormat format, int width, int height,
                                          int fps) {
  if (width <= 0 || height <= 0 || fps <= 0) {
    return sink_error(destination, "frame size and fps must be positive");
  }
  auto impl = std::make_unique<Impl>();
  impl->destination = destination;
  impl->format = format;
  impl->width = width;
  impl->height = height;
  if (format == VideoFormat::png_frames) {
    std::error_code ec;
    if (!std::filesystem::is_directory(destination, ec)) return sink_error(destination, "not a directory");
    return FrameSink(std::move(impl));
  }
  if (!have_ffmpeg()) return sink_error(destination, "video output needs the ffmpeg binary on PATH (Debian: ffmpeg)");

  char log_template[] = "/tmp/mimic-ffmpeg-XXXXXX";
  const int log_fd = ::mkstemp(log_template);
  if (log_fd < 0) return sink_error(destination, std::string("cannot create a log file: ") + std::strerror(errno));
  ::close(log_fd);
  impl->log_path = log_template;

  int fds[2];
  if (::pipe(fds) != 0) return sink_error(destination, std::string("pipe: ") + std::strerror(errno));
  ::fcntl(fds[1], F_SETFD, FD_CLOEXEC);
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  const std::string rate = std::to_string(fps);
  std::vector<std::string> args = {"ffmpeg",   "-hide_banner", "-loglevel", "error",       "-y", "-f",
                                   "rawvideo", "-pix_fmt",     "rgb24",     "-video_size", size, "-framerate",
                                   rate,       "-i",           "pipe:0",    "-an"};
  if (format == VideoFormat::mp4) {
    for (const char* a : {"-c:v", "libx264", "-pix_fmt", "yuv420p", "-preset", "medium", "-crf", "20", "-movflags",
                          "+faststart", "-f", "mp4"}) {
      args.emplace_back(a);
    }
  } else {
    // One palette for the whole clip (palettegen/paletteuse): far better than the default 256 web colours.
    for (const char* a : {"-filter_complex", "[0:v]split[a][b];[a]palettegen=stats_mode=full[p];[b][p]paletteuse",
                          "-loop", "0", "-f", "gif"}) {
      args.emplace_back(a);
    }
  }
  args.push_back(destination);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, impl->log_path.c_str(), O_WRONLY | O_TRUNC, 0600);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    return sink_error(destination, std::string("cannot start ffmpeg: ") + std::strerror(rc));
  }
  impl->pid = pid;
  impl->pipe_fd = fds[1];
  // A dying ffmpeg must surface as a write error with its message, not kill mimic with SIGPIPE.
  impl->old_sigpipe = std::signal(SIGPIPE, SIG_IGN);
  return FrameSink(std::move(impl));
}

core::Expected<void> FrameSink::write(const Image& frame) {
  Impl& m = *impl_;
  core::check(frame.width == m.width && frame.height == m.height,
              "FrameSink::write: frame size differs from the sink's");
  if (m.format == VideoFormat::png_frames) {
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, m.width, m.height);
    cairo_surface_flush(s);
    unsigned char* px = cairo_image_surface_get_data(s);
    const int stride = cairo_image_surface_get_stride(s);
    for (int y = 0; y < m.height; ++y) {
      auto* row = reinterpret_cast<std::uint32_t*>(px + static_cast<std::ptrdiff_t>(y) * stride);
      const std::uint8_t* in = frame.rgb.data() + static_cast<std::size_t>(y) * m.width * 3;
      for (int x = 0; x < m.width; ++x) {
        row[x] = (std::uint32_t{in[3 * x]} << 16) | (std::uint32_t{in[3 * x + 1]} << 8) | in[3 * x + 2];
      }
    }
    cairo_surface_mark_dirty(s);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", m.frames);
    const std::string path = m.destination + "/" + name;
    const cairo_status_t status = cairo_surface_write_to_png(s, path.c_str());
    cairo_surface_destroy(s);
    if (status != CAIRO_STATUS_SUCCESS)
      return sink_error(path, std::string("cannot write PNG: ") + cairo_status_to_string(status));
    ++m.frames;
    return {};
  }
  const auto* bytes = frame.rgb.data();
  std::size_t left = frame.rgb.size();
  while (left > 0) {
    const ssize_t n = ::write(m.pipe_fd, bytes, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string cause = std::strerror(errno);
      ::close(m.pipe_fd);
      m.pipe_fd = -1;
      int status = 0;
      ::waitpid(m.pid, &status, 0);
      m.pid = -1;
      std::signal(SIGPIPE, m.old_sigpipe);
      const std::string log = m.ffmpeg_log();
      return sink_error(m.destination, "ffmpeg stopped reading frames: " + (log.empty() ? cause : log));
    }
    bytes += n;
    left -= static_cast<std::size_t>(n);
  }
  ++m.frames;
  return {};
}

core::Expected<void> FrameSink::finish() {
  Impl& m = *impl_;
  if (m.format == VideoFormat::png_frames) return {};
  if (m.pid <= 0) return sink_error(m.destination, "ffmpeg is not running");
  ::close(m.pipe_fd);
  m.pipe_fd = -1;
  int status = 0;
  while (::waitpid(m.pid, &status, 0) < 0 && errno == EINTR) {
  }
  m.pid = -1;
  std::signal(SIGPIPE, m.old_sigpipe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string log = m.ffmpeg_log();
    return sink_error(m.destination, "ffmpeg failed" + (log.empty() ? std::string() : ": " + log));
  }
  if (m.frames == 0) return sink_error(m.destination, "no frames were written");
  return {};
}

}  // namespace mimic::envs::render
