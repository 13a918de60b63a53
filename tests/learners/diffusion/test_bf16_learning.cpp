#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.registry;
import mimic.policies;
import mimic.learners.diffusion;

// Issue 5's bf16-weight inference path, end to end (label learning, shortened budget): a trained
// diffusion policy denoised with bfloat16 weights succeeds as often as with float32 on the same
// episodes, initial states and noise streams. (The per-call noise-prediction error bound against
// float32 is Unet.Bf16WeightsStayCloseToFloat32.) Measured (seed 0, 3 epochs over 100 course
// demonstrations, DDIM-10, 40 episodes): float32 0.450, bf16 0.450, 0 of 40 episodes changed outcome;
// about 70 CPU-seconds.
using namespace mimic;
namespace ld = mimic::learners::diffusion;
namespace fs = std::filesystem;

namespace {
// The budget of DiffusionLearning's course-recipe test (3 epochs over 100 demonstrations) and a
// DDIM-10 evaluation of 40 episodes, evaluated twice more (float32 reloaded, then bf16).
constexpr int kEpochs = 3, kDemos = 100, kEpisodes = 40;
constexpr double kMinSuccess = 0.25;  // below this the comparison says little
constexpr double kMaxDiff = 0.1;      // 4 of 40 episodes
}  // namespace

TEST(DiffusionBf16, TrainedPolicySucceedsAsOftenWithBf16Weights) {
  const fs::path dir = fs::temp_directory_path() / ("mimic-bf16-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  ld::RunOptions o;
  o.env = "pointmaze-course";
  o.recipe = ld::course_recipe();
  o.recipe.epochs = kEpochs;
  o.demo_episodes = kDemos;
  o.eval_episodes = kEpisodes;
  o.sampler = policies::SamplerKind::ddim;
  o.sampling_steps = 10;
  o.seed = 0;
  o.print_tests = false;
  o.out_dir = dir.string();
  std::ostringstream out, log;
  auto r = ld::run(o, out, log);  // its final evaluation is the float32 one
  ASSERT_TRUE(r.has_value()) << r.error().message;
  auto env = envs::registry::make_env(o.env);
  ASSERT_TRUE(env);
  auto policy = ld::load_policy((dir / "final.ckpt").string());
  ASSERT_TRUE(policy) << policy.error().describe();
  (*policy)->set_sampler(policies::SamplerKind::ddim, 10);
  const auto seed = ld::final_eval_streams(o.seed).env_seed;
  // The reloaded float32 policy reproduces the run's evaluation exactly (the comparison below is
  // like for like), ...
  const auto f32 = ld::evaluate(**env, **policy, kEpisodes, seed);
  EXPECT_EQ(f32.success, r->eval.success);
  // ... and bf16 weights keep the success rate.
  (*policy)->set_bf16(true);
  const auto b16 = ld::evaluate(**env, **policy, kEpisodes, seed);
  int flipped = 0;
  for (int i = 0; i < kEpisodes; ++i) flipped += f32.success[i] != b16.success[i];
  std::printf("float32 success %.3f, bf16 success %.3f, %d of %d episodes changed outcome\n", f32.success_rate,
              b16.success_rate, flipped, kEpisodes);
  EXPECT_GE(f32.success_rate, kMinSuccess) << "the trained policy is too weak for the comparison to mean anything";
  EXPECT_LE(std::fabs(b16.success_rate - f32.success_rate), kMaxDiff);
  // The bf16 path really ran: the same chunk draw differs in its digits (the maze's 0/1 rewards
  // can make whole episodes identical).
  const auto& sp = (*policy)->spec();
  std::vector<float> cond(static_cast<std::size_t>(sp.obs_horizon) * sp.obs_dim, 0.1f);
  std::vector<float> chunk_b16(static_cast<std::size_t>(sp.pred_horizon) * sp.act_dim), chunk_f32(chunk_b16.size());
  std::vector<core::Rng> ra = {core::Rng(7)}, rb = {core::Rng(7)};
  (*policy)->sample_chunks(cond, 1, chunk_b16, ra);
  (*policy)->set_bf16(false);
  (*policy)->sample_chunks(cond, 1, chunk_f32, rb);
  EXPECT_NE(chunk_b16, chunk_f32);
  fs::remove_all(dir);
}
