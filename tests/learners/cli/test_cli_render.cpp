#include <gtest/gtest.h>

#include "run_mimic.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>
import mimic.envs.registry;

namespace reg = mimic::envs::registry;
namespace fs = std::filesystem;

namespace {

bool listed(const std::string& name) {
  const auto names = reg::env_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string sh(const std::string& command) {
  std::string out;
  if (std::FILE* p = ::popen(command.c_str(), "r")) {
    char buf[256];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

bool have_ffprobe() { return !sh("command -v ffprobe").empty() && !sh("command -v ffmpeg").empty(); }

// "width,height,frame rate,decoded frame count" of the first video stream.
std::string probe(const fs::path& file) {
  return sh(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=width,height,r_frame_rate,nb_read_frames -of csv=p=0 '" +
      file.string() + "'");
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::path(MIMIC_BINARY_DIR) / "test_scratch" / ("cli_render_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

// Reacher episodes are always 50 steps: k episodes give k * 51 frames (reset + every step).
TEST(CliRender, ReacherVideoHasOneFramePerResetAndStepAtFiftyFps) {
  if (!listed("reacher")) GTEST_SKIP() << "envs.reacher not built";
  if (!have_ffprobe()) GTEST_SKIP() << "ffmpeg/ffprobe not installed";
  const fs::path dir = scratch("reacher");
  const auto r = run_mimic::run(
      {"render", "--env", "reacher", "--expert", "--episodes", "2", "--seed", "4", "--out", (dir / "r.mp4").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(probe(dir / "r.mp4"), "480,480,50/1,102");
  const auto g = run_mimic::run({"render", "--env", "reacher", "--episodes", "1", "--seed", "4", "--size", "512",
                                 "--out", (dir / "r.gif").string()});
  ASSERT_EQ(g.status, 0) << g.err;
  EXPECT_EQ(probe(dir / "r.gif"), "512,512,50/1,51");
  // Only the two outputs: no temporaries left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 2);
}

TEST(CliRender, PendulumPngFramesAndNoHalfWrittenOutputOnFailure) {
  if (!listed("inverted-pendulum")) GTEST_SKIP() << "envs.inverted_pendulum not built";
  const fs::path dir = scratch("pendulum");
  const std::string frames = (dir / "frames").string() + "/";
  const auto r = run_mimic::run(
      {"render", "--env", "inverted-pendulum", "--expert", "--max-steps", "20", "--episodes", "3", "--out", frames});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "frames"), fs::directory_iterator{}), 63);  // LQR survives
  if (have_ffprobe())
    EXPECT_EQ(sh("ffprobe -v error -show_entries stream=width,height -of csv=p=0 '" + frames + "frame_000062.png'"),
              "480,480");
  // The directory is now non-empty: a second render refuses and leaves it as it was.
  const auto again = run_mimic::run({"render", "--env", "inverted-pendulum", "--out", frames});
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("directory exists and is not empty"), std::string::npos) << again.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "frames"), fs::directory_iterator{}), 63);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
}
