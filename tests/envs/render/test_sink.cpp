#include <gtest/gtest.h>

#include "render_fixture.h"

#include <unistd.h>
#include <filesystem>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.render;

namespace render = mimic::envs::render;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(MIMIC_BINARY_DIR) / "test_scratch" / ("sink_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

render::Image frame(int w, int h, int k) {
  render::Image im{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (std::size_t p = 0; p < im.rgb.size(); ++p) im.rgb[p] = static_cast<std::uint8_t>((p / 3 + 7 * k) % 251);
  return im;
}

// "frames,width,height" of the first video stream, counted by decoding.
std::string probe(const fs::path& file) {
  return render_fixture::run(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height -of csv=p=0 '" +
      file.string() + "'");
}

}  // namespace

TEST(FrameSink, FormatFromPath) {
  EXPECT_EQ(*render::format_for_path("a/b.mp4"), render::VideoFormat::mp4);
  EXPECT_EQ(*render::format_for_path("x.gif"), render::VideoFormat::gif);
  EXPECT_EQ(*render::format_for_path("frames/"), render::VideoFormat::png_frames);
  const auto bad = render::format_for_path("video.avi");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().describe().find("valid: a .mp4 file, a .gif file, or a directory"), std::string::npos);
}

TEST(FrameSink, PngFramesAreNumberedFiles) {
  const fs::path dir = scratch("png");
  auto sink = render::FrameSink::open(dir.string(), render::VideoFormat::png_frames, 64, 48, 25);
  ASSERT_TRUE(sink.has_value());
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(sink->write(frame(64, 48, k)).has_value());
  ASSERT_TRUE(sink->finish().has_value());
  EXPECT_TRUE(fs::exists(dir / "frame_000000.png"));
  EXPECT_TRUE(fs::exists(dir / "frame_000002.png"));
  EXPECT_FALSE(fs::exists(dir / "frame_000003.png"));
  if (render_fixture::have("ffprobe")) {
    EXPECT_EQ(render_fixture::run("ffprobe -v error -show_entries stream=width,height -of csv=p=0 '" +
                                  (dir / "frame_000001.png").string() + "'"),
              "64,48");
  }
}

TEST(FrameSink, Mp4AndGifHaveEveryFrameAtTheRightSize) {
  if (!render::have_ffmpeg() || !render_fixture::have("ffprobe")) GTEST_SKIP() << "ffmpeg/ffprobe not installed";
  const fs::path dir = scratch("video");
  for (const auto& [name, fmt] :
       {std::pair{"clip.mp4", render::VideoFormat::mp4}, std::pair{"clip.gif", render::VideoFormat::gif}}) {
    const fs::path file = dir / name;
    auto sink = render::FrameSink::open(file.string(), fmt, 480, 480, 50);
    ASSERT_TRUE(sink.has_value()) << sink.error().describe();
    for (int k = 0; k < 37; ++k) ASSERT_TRUE(sink->write(frame(480, 480, k)).has_value());
    ASSERT_TRUE(sink->finish().has_value());
    EXPECT_EQ(sink->frames(), 37);
    EXPECT_EQ(probe(file), "480,480,37") << name;
  }
  EXPECT_EQ(
      render_fixture::run("ffprobe -v error -select_streams v:0 -show_entries stream=codec_name,pix_fmt,r_frame_rate "
                          "-of csv=p=0 '" +
                          (dir / "clip.mp4").string() + "'"),
      "h264,yuv420p,50/1");
}

TEST(FrameSink, FfmpegFailureIsAnErrorWithItsMessage) {
  if (!render::have_ffmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  auto sink = render::FrameSink::open("/nonexistent-dir/x.mp4", render::VideoFormat::mp4, 64, 64, 10);
  ASSERT_TRUE(sink.has_value());
  bool failed = false;
  for (int k = 0; k < 200 && !failed; ++k) failed = !sink->write(frame(64, 64, k)).has_value();
  if (!failed) {
    const auto done = sink->finish();
    ASSERT_FALSE(done.has_value());
    EXPECT_EQ(done.error().describe().rfind("/nonexistent-dir/x.mp4: ffmpeg", 0), 0u) << done.error().describe();
  }
}
