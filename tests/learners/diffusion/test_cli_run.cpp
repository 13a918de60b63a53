// The handout's `mimic main --env pointmaze --train diffusion --policy diffusion` through the built
// binary, on a tiny network (3 demonstrations, 1 epoch, DDIM-3): the checkpoint saved again under
// the handout's name (diffusion_pointmaze_diffusion_final.ckpt, like the other aliases').
#include <gtest/gtest.h>
#include <unistd.h>

#include "run_mimic.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace {

// This process's scratch folder, removed at exit.
struct Scratch {
  fs::path root = fs::temp_directory_path() / ("mimic-diffusion-cli-" + std::to_string(::getpid()));
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
} g_scratch;

fs::path scratch(const std::string& name) {
  const auto dir = g_scratch.root / name;
  fs::remove_all(dir);
  return dir;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `mimic main --env <env> --train diffusion --policy diffusion` on a tiny network: 3 demonstrations,
// the course recipe's single epoch, 3 evaluation episodes sampled with DDIM-3.
std::vector<std::string> tiny_alias(const std::string& env, const fs::path& out) {
  std::vector<std::string> a = {"main", "--env", env, "--train", "diffusion", "--policy", "diffusion", "--recipe",
                                "course", "--expert-episodes", "3", "--set", "epochs=1", "--set", "down_dims=16,32",
                                "--set", "embed_dim=16", "--set", "eval_episodes=3", "--sampler", "ddim",
                                "--sampling-steps", "3", "--out", out.string()};
  return a;
}

const run_mimic::Result& alias_run() {
  static const run_mimic::Result pointmaze = run_mimic::run(tiny_alias("pointmaze", scratch("pointmaze")));
  return pointmaze;
}

}  // namespace

TEST(DiffusionCli, HandoutAliasAlsoSavesTheHandoutNamedCheckpoint) {
  const auto& r = alias_run();
  ASSERT_EQ(r.status, 0) << r.err;
  const auto dir = g_scratch.root / "pointmaze";
  ASSERT_TRUE(fs::exists(dir / "final.ckpt"));
  ASSERT_TRUE(fs::exists(dir / "diffusion_pointmaze_diffusion_final.ckpt"));
  // The same policy, in the same format as final.ckpt (written atomically: no temporaries left).
  EXPECT_TRUE(read_all(dir / "final.ckpt") == read_all(dir / "diffusion_pointmaze_diffusion_final.ckpt"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // A saved handout checkpoint evaluates like any other (mimic eval reads the run's metadata).
  const auto ev = run_mimic::run({"eval", "--checkpoint", (dir / "diffusion_pointmaze_diffusion_final.ckpt").string()});
  ASSERT_EQ(ev.status, 0) << ev.err;
  EXPECT_NE(ev.out.find("test 2, success "), std::string::npos) << ev.out;
}

