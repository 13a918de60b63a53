// The handout's `mimic main --env pointmaze --train diffusion --policy diffusion` through the built
// binary, on a tiny network (3 demonstrations, 1 epoch, DDIM-3): the checkpoint saved again under
// the handout's name (diffusion_pointmaze_diffusion_final.ckpt, like the other aliases'), and
// `--video N` filming the first N final-evaluation episodes with mimic.learners.cli's recorder —
// the episodes the `test k` lines report (ffprobe checks codec, size, rate and frame count).
#include <gtest/gtest.h>

#include "extras_fixture.h"  // run_mimic.h, test_scratch.h's per-process folder, slurp
#include "run_mimic.h"
#include "video_probe.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// This process's scratch folder (removed at exit) and a fresh sub-folder `name` of it.
fs::path scratch_root() { return test_scratch::per_process("mimic-diffusion-cli"); }
fs::path scratch(const std::string& name) {
  const auto dir = scratch_root() / name;
  fs::remove_all(dir);
  return dir;
}

// `mimic main --env <env> --train diffusion --policy diffusion` on a tiny network: 3 demonstrations,
// the course recipe's single epoch, 3 evaluation episodes sampled with DDIM-3.
std::vector<std::string> tiny_alias(const std::string& env, const fs::path& out, bool video) {
  std::vector<std::string> a = {"main",
                                "--env",
                                env,
                                "--train",
                                "diffusion",
                                "--policy",
                                "diffusion",
                                "--recipe",
                                "course",
                                "--expert-episodes",
                                "3",
                                "--set",
                                "epochs=1",
                                "--set",
                                "down_dims=16,32",
                                "--set",
                                "embed_dim=16",
                                "--set",
                                "eval_episodes=3",
                                "--sampler",
                                "ddim",
                                "--sampling-steps",
                                "3",
                                "--out",
                                out.string()};
  if (video) a.insert(a.end(), {"--video", "2"});
  return a;
}

// The handout's own command, unfilmed.
run_mimic::Result pointmaze_run() { return run_mimic::run(tiny_alias("pointmaze", scratch("pointmaze"), false)); }
// Reacher's (dense rewards, so every `test k` line differs), filmed.
run_mimic::Result filmed_reacher_run() { return run_mimic::run(tiny_alias("reacher", scratch("reacher"), true)); }

// "codec,width,height,pix_fmt,r_frame_rate,frames" of a file's first video stream, as ffprobe says.
std::string stream_facts(const fs::path& file) {
  auto kv = video_probe::probe(file.string());
  if (kv.empty()) return "(ffprobe failed)";
  return kv["codec_name"] + "," + kv["width"] + "," + kv["height"] + "," + kv["pix_fmt"] + "," + kv["r_frame_rate"] +
         "," + kv["nb_read_frames"];
}

}  // namespace

TEST(DiffusionCli, HandoutAliasAlsoSavesTheHandoutNamedCheckpoint) {
  const auto r = pointmaze_run();
  ASSERT_EQ(r.status, 0) << r.err;
  const auto dir = scratch_root() / "pointmaze";
  ASSERT_TRUE(fs::exists(dir / "final.ckpt"));
  ASSERT_TRUE(fs::exists(dir / "diffusion_pointmaze_diffusion_final.ckpt"));
  // The same policy, in the same format as final.ckpt (written atomically: no temporaries left).
  EXPECT_TRUE(extras::slurp(dir / "final.ckpt") == extras::slurp(dir / "diffusion_pointmaze_diffusion_final.ckpt"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // A saved handout checkpoint evaluates like any other (mimic eval reads the run's metadata).
  const auto ev = run_mimic::run({"eval", "--checkpoint", (dir / "diffusion_pointmaze_diffusion_final.ckpt").string()});
  ASSERT_EQ(ev.status, 0) << ev.err;
  EXPECT_NE(ev.out.find("test 2, success "), std::string::npos) << ev.out;
}

TEST(DiffusionCli, VideoFilmsTheEpisodesTheTestLinesReport) {
  if (!video_probe::have_ffmpeg()) GTEST_SKIP() << "ffmpeg/ffprobe not on PATH";
  const auto r = filmed_reacher_run();
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(scratch_root() / "reacher" / "diffusion_reacher_diffusion_final.ckpt"));
  const auto videos = scratch_root() / "reacher" / "videos";
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(videos)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names, (std::vector<std::string>{"eval_000.mp4", "eval_001.mp4"}));  // --video 2 of 3; no temporaries
  for (int k = 0; k < 2; ++k) {
    const auto file = videos / names[static_cast<std::size_t>(k)];
    // The film is the evaluation's episode k: its stderr line repeats stdout's `test k` line (the
    // reward to 17 digits) and counts the reset and reacher-v4's 50 steps.
    const std::string head = "test " + std::to_string(k) + ", ";
    const auto at = r.out.find(head);
    ASSERT_NE(at, std::string::npos) << r.out;
    const std::string test_line = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_NE(r.err.find("video: " + file.string() + " (" + test_line + ", 51 frames)"), std::string::npos)
        << r.err << "\nwanted: " << test_line;
    EXPECT_EQ(stream_facts(file), "h264,480,480,yuv420p,50/1,51") << file;
  }
  EXPECT_EQ(r.out.find("video:"), std::string::npos);                    // stdout keeps the handout's lines only
  EXPECT_EQ(r.out.find("Success rate:"), r.out.rfind("Success rate:"));  // the summary once
}

TEST(DiffusionCli, VideoWithoutFfmpegIsExitTwoBeforeAnythingIsWritten) {
  const auto out = scratch("no-ffmpeg");
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", "/nonexistent", 1);  // the child inherits it: no ffmpeg to find
  const auto r = run_mimic::run(tiny_alias("pointmaze", out, true));
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--video needs the ffmpeg binary on PATH"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}
