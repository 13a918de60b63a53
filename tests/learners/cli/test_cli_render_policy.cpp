#include <gtest/gtest.h>

#include "run_mimic.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.registry;
import mimic.policies;

namespace reg = mimic::envs::registry;
namespace pol = mimic::policies;
namespace fs = std::filesystem;

namespace {

fs::path scratch() {
  const fs::path dir = fs::path(MIMIC_BINARY_DIR) / "test_scratch" / ("render_policy_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// An untrained (freshly initialised) Gaussian policy for reacher-v4, saved as mimic train would.
std::string save_policy(const fs::path& dir, int obs_dim) {
  pol::PolicySpec spec;
  spec.kind = pol::PolicyKind::gaussian;
  spec.obs_dim = obs_dim;
  spec.act_dim = 2;
  spec.hidden_dim = 16;
  auto policy = pol::make_policy(spec);
  EXPECT_TRUE(policy.has_value());
  mimic::core::Rng rng(1);
  (*policy)->init(rng);
  const std::string path = (dir / ("p" + std::to_string(obs_dim) + ".ckpt")).string();
  EXPECT_TRUE(pol::save_policy(path, **policy, {{"env", "reacher-v4"}, {"episode_length", "20"}}).has_value());
  return path;
}

}  // namespace

TEST(CliRenderPolicy, CheckpointPicksEnvAndEpisodeLengthAndMismatchesAreBadInput) {
  const auto names = reg::env_names();
  if (std::find(names.begin(), names.end(), "reacher-v4") == names.end()) GTEST_SKIP() << "envs.reacher not built";
  const fs::path dir = scratch();
  const std::string ckpt = save_policy(dir, 11);
  const std::string frames = (dir / "frames").string() + "/";
  const auto r =
      run_mimic::run({"render", "--checkpoint", ckpt, "--episodes", "2", "--deterministic", "--out", frames});
  ASSERT_EQ(r.status, 0) << r.err;
  // env from the checkpoint (reacher-v4), 20-step episodes from its episode_length: 2 x 21 frames.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "frames"), fs::directory_iterator{}), 42);
  const auto wrong =
      run_mimic::run({"render", "--checkpoint", ckpt, "--env", "reacher", "--out", (dir / "x.mp4").string()});
  EXPECT_EQ(wrong.status, 2);
  EXPECT_EQ(wrong.err, "checkpoint " + ckpt + ": obs_dim 11 != env obs_dim 10\n");
  const auto missing = run_mimic::run({"render", "--checkpoint", "no/such.ckpt", "--out", (dir / "x.mp4").string()});
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err.rfind("checkpoint no/such.ckpt: ", 0), 0u) << missing.err;
  const auto both = run_mimic::run({"render", "--checkpoint", ckpt, "--expert", "--out", (dir / "x.mp4").string()});
  EXPECT_EQ(both.status, 2);
  EXPECT_FALSE(fs::exists(dir / "x.mp4"));
}
