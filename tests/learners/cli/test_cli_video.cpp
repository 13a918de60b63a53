// `--video [N]`: the first N episodes of the final evaluation filmed under runs/NAME/videos/ (checked
// with ffprobe: H.264, one frame per reset and step, the env's size), the same episodes the `test k`
// lines report; and `--preset handout` of `mimic main --task dagger` resolving to docs/algorithms.md §4.2.
#include <gtest/gtest.h>
#include <unistd.h>

#include "run_mimic.h"
#include "video_probe.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string scratch(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("mimic-cli-video-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  return dir.string();
}

// "test k, success X, reward R" of stdout.
std::string test_line(const std::string& out, int k) {
  const std::string head = "test " + std::to_string(k) + ", ";
  const auto p = out.find(head);
  if (p == std::string::npos) return "";
  return out.substr(p, out.find('\n', p) - p);
}

}  // namespace

TEST(CliVideo, FirstEvaluationEpisodesAreFilmedAtomically) {
  if (!video_probe::have_ffmpeg()) GTEST_SKIP() << "ffmpeg/ffprobe not on PATH";
  const std::string run = scratch("bc");
  const auto r =
      run_mimic::run({"train", "--env", "reacher-v4", "--algo", "bc", "--policy", "gaussian", "--expert-episodes", "2",
                      "--set", "num_epochs=3", "--set", "eval_episodes=4", "--video", "2", "--out", run});
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(run + "/videos")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"eval_000.mp4", "eval_001.mp4"}));  // no temporaries left
  for (int k = 0; k < 2; ++k) {
    const std::string file = run + "/videos/eval_00" + std::to_string(k) + ".mp4";
    auto kv = video_probe::probe(file);
    EXPECT_EQ(kv["codec_name"], "h264") << file;
    EXPECT_EQ(kv["pix_fmt"], "yuv420p") << file;
    EXPECT_EQ(kv["width"], "480");
    EXPECT_EQ(kv["height"], "480");
    EXPECT_EQ(kv["nb_read_frames"], "51") << file;  // the reset and 50 steps of reacher-v4
    EXPECT_EQ(kv["r_frame_rate"], "50/1");
    // The film is the evaluation's own episode k: its stderr line repeats stdout's test line.
    const std::string line = test_line(r.out, k);
    ASSERT_FALSE(line.empty()) << r.out;
    EXPECT_NE(r.err.find("video: " + file + " (" + line + ", 51 frames)"), std::string::npos) << r.err << "\n" << line;
  }
  // The summary is printed once and stdout carries no video lines.
  EXPECT_EQ(r.out.find("video:"), std::string::npos);
  EXPECT_EQ(r.out.find("Success rate:"), r.out.rfind("Success rate:"));
}

TEST(CliVideo, FlagAloneFilmsThreeAndNeverMoreThanTheEvaluation) {
  if (!video_probe::have_ffmpeg()) GTEST_SKIP() << "ffmpeg/ffprobe not on PATH";
  const std::string run = scratch("alone");
  const auto r = run_mimic::run({"main", "--task", "policy_gradient", "--set", "num_iters=2", "--set", "num_trajs=3",
                                 "--set", "eval_episodes=2", "--video", "--out", run});
  ASSERT_EQ(r.status, 0) << r.err;
  int films = 0;
  for (const auto& e : fs::directory_iterator(run + "/videos")) films += e.path().extension() == ".mp4" ? 1 : 0;
  EXPECT_EQ(films, 2);  // --video alone asks for 3; the evaluation has 2 episodes
  auto kv = video_probe::probe(run + "/videos/eval_001.mp4");
  EXPECT_EQ(kv["codec_name"], "h264");
  EXPECT_FALSE(kv["nb_read_frames"].empty());
}

TEST(CliVideo, BadCountIsExitTwoBeforeAnythingIsWritten) {
  const std::string run = scratch("bad");
  const auto r = run_mimic::run(
      {"train", "--env", "reacher-v4", "--algo", "bc", "--policy", "gaussian", "--video", "-1", "--out", run});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--video"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(run));
}

TEST(CliPreset, HandoutDaggerResolvesToAlgorithmsFourTwo) {
  // docs/algorithms.md §4.2: BCPolicy(11, 2, hidden 1000, depth 3); Adam lr 1e-3; 10 iterations x 400 epochs of
  // batches of 32 (5 demonstrations of 50 steps: 250 // 32 = 7 batches in the first); MSE; 10
  // deterministic rollouts of 50 steps per iteration; evaluation deterministic over 100 episodes.
  const auto r = run_mimic::run({"main", "--task", "dagger", "--preset", "handout", "--help-config"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("config keys of algo dagger (mlp course 571 defaults on reacher-v4)"), std::string::npos)
      << r.out;
  const std::map<std::string, std::string> want = {{"hidden_dim", "1000"},
                                                   {"hidden_depth", "3"},
                                                   {"lr", "1e-3"},
                                                   {"num_dagger_iters", "10"},
                                                   {"epochs_per_iter", "400"},
                                                   {"batch_size", "32"},
                                                   {"mse_reduction", "mean_all"},
                                                   {"num_trajs_per_dagger", "10"},
                                                   {"episode_length", "50"},
                                                   {"rollout_deterministic", "true"},
                                                   {"expert_episodes", "5"},
                                                   {"beta_schedule", "none"},
                                                   {"eval_deterministic", "true"},
                                                   {"eval_episodes", "100"},
                                                   {"log_every", "0"}};
  std::map<std::string, std::string> got;
  std::size_t start = 0;
  while ((start = r.out.find('\n', start)) != std::string::npos) {
    ++start;
    const auto open = r.out.find(" (", start), comma = r.out.find(", default ", start),
               close = r.out.find("): ", start);
    if (open == std::string::npos || comma == std::string::npos || close == std::string::npos) break;
    got[r.out.substr(start, open - start)] = r.out.substr(comma + 10, close - comma - 10);
  }
  for (const auto& [key, value] : want) EXPECT_EQ(got[key], value) << key;
  EXPECT_EQ(std::stoi(got["expert_episodes"]) * std::stoi(got["episode_length"]) / std::stoi(got["batch_size"]), 7);
  // The alias without the preset differs in exactly the documented three keys.
  const auto alias = run_mimic::run({"main", "--task", "dagger", "--help-config"});
  ASSERT_EQ(alias.status, 0);
  int differing = 0;
  std::size_t a = 0, b = 0;
  while (a < r.out.size() && b < alias.out.size()) {
    const auto ea = r.out.find('\n', a), eb = alias.out.find('\n', b);
    differing += r.out.compare(a, ea - a, alias.out, b, eb - b) != 0 ? 1 : 0;
    a = ea + 1;
    b = eb + 1;
  }
  EXPECT_EQ(differing, 3) << r.out << alias.out;
  // The preset is the 571 DAgger's alone.
  const auto bad = run_mimic::run({"main", "--task", "behavior_cloning", "--preset", "handout"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--preset handout applies only to --task dagger"), std::string::npos) << bad.err;
}
