// The diffusion policy through every command that takes a checkpoint: a tiny `mimic train --algo
// diffusion` run, then `mimic eval` (the run's own summary back, plus the Wilson line; sampler
// flags; bad flags are exit 2 with one line), `mimic render` and `mimic export`.
#include <gtest/gtest.h>

#include "extras_fixture.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// A small network (--set down_dims/embed_dim) so the run takes a few seconds.
std::vector<std::string> tiny_diffusion(const std::string& out) {
  return {"train",
          "--env",
          "reacher-v4",
          "--algo",
          "diffusion",
          "--policy",
          "diffusion",
          "--recipe",
          "maniskill",
          "--expert-episodes",
          "4",
          "--set",
          "total_iters=40",
          "--set",
          "batch_size=16",
          "--set",
          "down_dims=16,32",
          "--set",
          "embed_dim=16",
          "--set",
          "eval_every=0",
          "--set",
          "eval_episodes=6",
          "--sampler",
          "ddim",
          "--sampling-steps",
          "4",
          "--out",
          out};
}

const fs::path& diffusion_run() {
  static const fs::path dir = [] {
    const auto d = extras::scratch() / "diffusion";
    const auto r = run_mimic::run(tiny_diffusion(d.string()));
    EXPECT_EQ(r.status, 0) << r.err;
    return d;
  }();
  return dir;
}

std::string summary(const std::string& out) {
  const auto at = out.find("Success rate:");
  if (at == std::string::npos) return "(no summary)";
  const auto end = out.find("Average reward (all):", at);
  return out.substr(at, out.find('\n', end) - at + 1);
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST(CliDiffusion, EvalReproducesTheRunsSummaryWithAWilsonLine) {
  const auto dir = diffusion_run();
  ASSERT_TRUE(fs::exists(dir / "final.ckpt"));
  EXPECT_TRUE(fs::exists(dir / "eval.json"));
  EXPECT_FALSE(fs::exists(dir / "resume.ckpt"));  // removed once the run finished
  // The training run's final summary (stdout of that run is not kept; re-run eval with its seed).
  const auto e = run_mimic::run({"eval", "--checkpoint", (dir / "final.ckpt").string(), "--seed", "0"});
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_NE(e.out.find("test 5, success "), std::string::npos) << e.out;  // 6 episodes from the metadata
  EXPECT_NE(e.out.find("Success rate 95% Wilson interval:  ["), std::string::npos) << e.out;
  const auto json = extras::slurp(dir / "eval.json");
  EXPECT_NE(json.find("\"wilson_low\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"episodes\": 6"), std::string::npos) << json;
}

TEST(CliDiffusion, EvalMatchesTheTrainingRunsPrintedSummary) {
  const auto dir = extras::scratch() / "diffusion-printed";
  const auto t = run_mimic::run(tiny_diffusion(dir.string()));
  ASSERT_EQ(t.status, 0) << t.err;
  const auto e = run_mimic::run({"eval", "--checkpoint", (dir / "final.ckpt").string(), "--quiet"});
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_EQ(summary(e.out), summary(t.out));
  // Another sampler is another evaluation, still printed the same way.
  const auto ddpm = run_mimic::run({"eval", "--checkpoint", (dir / "final.ckpt").string(), "--quiet", "--sampler",
                                    "ddpm", "--episodes", "3", "--deterministic"});
  ASSERT_EQ(ddpm.status, 0) << ddpm.err;
  EXPECT_EQ(lines(ddpm.out), 4) << ddpm.out;
}

TEST(CliDiffusion, BadSamplerFlagsAreExitTwoWithOneLine) {
  const auto ckpt = (diffusion_run() / "final.ckpt").string();
  auto r = run_mimic::run({"eval", "--checkpoint", ckpt, "--sampler", "euler"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("euler"), std::string::npos) << r.err;
  r = run_mimic::run({"eval", "--checkpoint", ckpt, "--sampler", "ddim", "--sampling-steps", "500"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("1..100"), std::string::npos) << r.err;
  // Sampler flags on a Gaussian checkpoint are refused, not ignored.
  const auto gauss = extras::tiny_run("gaussian", "gaussian-for-diffusion-flags");
  r = run_mimic::run({"eval", "--checkpoint", (gauss / "final.ckpt").string(), "--sampler", "ddim"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("diffusion checkpoints only"), std::string::npos) << r.err;
  // A bad network size from --set is rejected before the run folder exists.
  const auto never = extras::scratch() / "diffusion-bad-set";
  auto args = tiny_diffusion(never.string());
  args.insert(args.end(), {"--set", "down_dims=10,20"});
  r = run_mimic::run(args);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_FALSE(fs::exists(never));
}

TEST(CliDiffusion, RenderAndExportTakeADiffusionCheckpoint) {
  const auto dir = diffusion_run();
  const auto frames = dir / "frames";
  const auto r = run_mimic::run({"render", "--checkpoint", (dir / "final.ckpt").string(), "--episodes", "2",
                                 "--sampler", "ddim", "--sampling-steps", "2", "--out", frames.string() + "/"});
  ASSERT_EQ(r.status, 0) << r.err;
  // reacher-v4's 50-step episodes from the checkpoint's episode_length: 2 x 51 frames.
  EXPECT_EQ(std::distance(fs::directory_iterator(frames), fs::directory_iterator{}), 102);
  const auto x = run_mimic::run(
      {"export", "--checkpoint", (dir / "final.ckpt").string(), "--format", "npz", "--out", (dir / "w.npz").string()});
  ASSERT_EQ(x.status, 0) << x.err;
  EXPECT_NE(x.out.find("final_conv.1.weight"), std::string::npos) << x.out;
}

TEST(CliDiffusion, ServeAnswersPolicyWithTheDiffusionCheckpoint) {
  const auto ckpt = (diffusion_run() / "final.ckpt").string();
  const std::string input =
      "{\"cmd\":\"spec\"}\n{\"cmd\":\"reset\",\"seed\":1}\n{\"cmd\":\"policy\"}\n{\"cmd\":\"step\",\"action\":[0.1,0]}"
      "\n"
      "{\"cmd\":\"policy\"}\n{\"cmd\":\"close\"}\n";
  const auto r = run_mimic::run({"serve", "--checkpoint", ckpt}, input);  // env reacher-v4 from the checkpoint
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(lines(r.out), 6) << r.out;
  EXPECT_NE(r.out.find("\"has_policy\":true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"policy\":\"diffusion unet[16,32]"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"ok\":false"), std::string::npos) << r.out;
  // The same requests give the same replies (the policy's stream restarts at the seeded reset).
  EXPECT_EQ(run_mimic::run({"serve", "--checkpoint", ckpt}, input).out, r.out);
  const auto bad = run_mimic::run({"serve", "--checkpoint", ckpt, "--env", "pointmaze-course"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(lines(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("obs_dim"), std::string::npos) << bad.err;
}

namespace {

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::size_t at = 0;
  while (at < text.size()) {
    const auto nl = text.find('\n', at);
    const std::string line = text.substr(at, nl - at);
    at = nl == std::string::npos ? text.size() : nl + 1;
    std::vector<std::string> cells;
    std::size_t c = 0;
    while (true) {
      const auto comma = line.find(',', c);
      cells.push_back(line.substr(c, comma - c));
      if (comma == std::string::npos) break;
      c = comma + 1;
    }
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

// Issue 4 §3: a diffusion run folder has what every run's has — config.json, metrics.csv in the
// shared columns (a loss row every total/20 steps, evaluation cells where periodic evaluations
// ran, the final evaluation as the epoch -1 row), loss.png and success.png — and `mimic plot` redraws it.
TEST(CliDiffusion, RunWritesConfigMetricsAndPlotsLikeEveryRun) {
  const auto dir = extras::scratch() / "diffusion-records";
  auto args = tiny_diffusion(dir.string());
  // Evaluations at step 15 (between loss rows) and 30 (on one); loss rows every 40 / 20 = 2 steps.
  args.insert(args.end(), {"--set", "eval_every=15", "--set", "periodic_eval_episodes=2"});
  const auto r = run_mimic::run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto config = extras::slurp(dir / "config.json");
  EXPECT_NE(config.find("\"algo\": \"diffusion\""), std::string::npos) << config;
  EXPECT_NE(config.find("\"total_iters\": 40"), std::string::npos) << config;
  EXPECT_NE(config.find("\"eval_every_episodes\": 2"), std::string::npos) << config;
  const auto rows = csv_rows(extras::slurp(dir / "metrics.csv"));
  ASSERT_EQ(rows.size(), 1u + 20u + 1u + 1u);  // header, 20 loss rows, the step-15 evaluation, the final one
  EXPECT_EQ(rows[0], (std::vector<std::string>{"step", "epoch", "loss", "eval_success", "eval_reward"}));
  std::vector<std::string> evaluated;
  long long last = 0;
  for (std::size_t i = 1; i + 1 < rows.size(); ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    ASSERT_EQ(rows[i].size(), 5u);
    const long long step = std::stoll(rows[i][0]);
    EXPECT_GT(step, last);
    last = step;
    EXPECT_FALSE(rows[i][2].empty());  // every row carries a mean training loss
    EXPECT_GT(std::stod(rows[i][2]), 0.0);
    EXPECT_EQ(rows[i][3].empty(), rows[i][4].empty());
    if (!rows[i][3].empty()) evaluated.push_back(rows[i][0]);
  }
  EXPECT_EQ(last, 40);
  EXPECT_EQ(evaluated, (std::vector<std::string>{"15", "30"}));
  const auto& final_row = rows.back();
  ASSERT_EQ(final_row.size(), 5u);
  EXPECT_EQ(final_row[0], "-1");
  EXPECT_EQ(final_row[1], "-1");
  EXPECT_NE(extras::slurp(dir / "eval.json").find("\"episodes\": 6"), std::string::npos);
  for (const char* png : {"loss.png", "success.png"}) {
    EXPECT_EQ(extras::slurp(dir / png).substr(0, 4), std::string("\x89PNG")) << png;
    fs::remove(dir / png);
  }
  const auto p = run_mimic::run({"plot", dir.string()});
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_TRUE(fs::exists(dir / "loss.png") && fs::exists(dir / "success.png"));
}
