#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "../alloc_counter.h"
#include "../env_test_util.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.inverted_pendulum;

namespace ip = mimic::envs::inverted_pendulum;

namespace {

std::uint64_t trajectory_hash(std::uint64_t seed) {
  auto env = ip::make_inverted_pendulum();
  auto d = env->make_data(8);
  d.auto_reset = true;
  env->reset(d, seed);
  mimic::core::Rng rng(seed + 1);
  std::vector<double> actions(8);
  mimic::core::Hasher h;
  for (int t = 0; t < 200; ++t) {
    mimic::envs::random_actions(env->spec(), rng, actions, 0.1);
    env->step(d, actions);
    h.update(std::span<const double>(d.obs));
    h.update(std::span<const double>(d.reward));
    h.update(std::span<const double>(d.qvel));
  }
  return h.digest();
}

}  // namespace

TEST(PendulumEnv, SpecsAndEpisodeCap) {
  auto v5 = ip::make_inverted_pendulum();
  EXPECT_EQ(v5->spec().name, "inverted-pendulum");
  EXPECT_EQ(v5->spec().obs_dim, 4);
  EXPECT_EQ(v5->spec().max_steps, 1000);
  EXPECT_EQ(v5->spec().act_low[0], -3.0);
  auto course = ip::make_inverted_pendulum(200, ip::Version::v4);
  EXPECT_EQ(course->spec().name, "inverted-pendulum-v4");
  EXPECT_EQ(course->spec().max_steps, 200);
}

TEST(PendulumEnv, ResetDistributionMatchesGymnasium) {
  auto env = ip::make_inverted_pendulum();
  constexpr int n = 20000;
  auto d = env->make_data(n);
  env->reset(d, 4);
  double mean[4] = {}, max_abs = 0.0, mean_sq = 0.0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) {
      const double x = d.obs[i * 4 + k];
      mean[k] += x / n;
      max_abs = std::max(max_abs, std::abs(x));
      mean_sq += x * x / (4.0 * n);
    }
  EXPECT_LT(max_abs, 0.01);
  EXPECT_GT(max_abs, 0.0099);
  for (const double m : mean) EXPECT_NEAR(m, 0.0, 2.5e-4);  // sd of the mean: 0.0058 / sqrt(n) = 4e-5
  EXPECT_NEAR(mean_sq, 1e-4 / 3.0, 2e-6);                   // U(-0.01, 0.01): E x^2 = 3.33e-5
}

TEST(PendulumEnv, SuccessMeansSurvivingTheCap) {
  auto env = ip::make_inverted_pendulum(5, ip::Version::v5);
  auto d = env->make_data(1);
  env->reset(d, 1);
  for (int t = 0; t < 5; ++t) {
    env->step(d, std::vector<double>{0.0});
    EXPECT_FALSE(d.terminated[0]);
    EXPECT_EQ(d.success[0], t == 4 ? 1 : 0);
    EXPECT_EQ(d.truncated[0], t == 4 ? 1 : 0);
  }
  // With auto-reset the finishing step's success survives the reset.
  d.auto_reset = true;
  env->reset(d, 1);
  for (int t = 0; t < 5; ++t) env->step(d, std::vector<double>{0.0});
  EXPECT_TRUE(d.success[0]);
  EXPECT_TRUE(d.truncated[0]);
  EXPECT_EQ(d.elapsed[0], 0);
}

TEST(PendulumEnv, NonFiniteActionAndBlowUpAreFlagged) {
  auto env = ip::make_inverted_pendulum();
  auto d = env->make_data(2);
  env->reset(d, 2);
  const auto obs = d.obs;
  env->step(d, std::vector<double>{0.0, -std::numeric_limits<double>::infinity()});
  EXPECT_FALSE(d.invalid[0]);
  EXPECT_TRUE(d.invalid[1]);
  EXPECT_TRUE(d.terminated[1]);
  EXPECT_EQ(d.reward[1], 0.0);
  for (int k = 4; k < 8; ++k) EXPECT_EQ(d.obs[k], obs[k]);
  env->set_state(d, 0, std::vector<double>{0.0, 0.1}, std::vector<double>{1e300, 1e300});
  env->step(d, std::vector<double>{0.0, 0.0});
  EXPECT_TRUE(d.invalid[0]);
  EXPECT_TRUE(d.terminated[0]);
  EXPECT_EQ(d.qpos[1], 0.1);
}

TEST(PendulumEnv, BatchedEnvEqualsTheSameEnvAlone) {
  auto env = ip::make_inverted_pendulum();
  auto batch = env->make_data(64);
  batch.auto_reset = true;
  env->reset(batch, 8);
  const int i = 21;
  auto alone = env->make_data(1);
  alone.auto_reset = true;
  alone.rng[0] = mimic::core::Rng(8).split(i).state();
  env->reset_env(alone, 0);
  mimic::core::Rng rng(6);
  std::vector<double> actions(64);
  for (int t = 0; t < 150; ++t) {
    mimic::envs::random_actions(env->spec(), rng, actions, 0.1);
    env->step(batch, actions);
    env->step(alone, std::span<const double>(&actions[i], 1));
    for (int k = 0; k < 4; ++k) ASSERT_EQ(batch.obs[i * 4 + k], alone.obs[k]) << "t=" << t;
    ASSERT_EQ(batch.terminated[i], alone.terminated[0]);
  }
}

// One test, two processes: the child (this binary rerun on this test alone) prints its hash and stops.
TEST(PendulumEnv, SameSeedSameHashInTwoProcesses) {
  const std::uint64_t here = trajectory_hash(42);
  const auto child = envtest::hash_in_child_process(here);
  if (!child) return;
  EXPECT_EQ(*child, here);
  EXPECT_EQ(here, trajectory_hash(42));
  EXPECT_NE(here, trajectory_hash(43));
}

TEST(PendulumEnv, StepLoopDoesNotAllocate) {
  auto env = ip::make_inverted_pendulum();
  auto d = env->make_data(16);
  d.auto_reset = true;
  env->reset(d, 1);
  mimic::core::Rng rng(2);
  std::vector<double> actions(16);
  env->step(d, actions);
  g_allocations = 0;
  g_counting = true;
  for (int t = 0; t < 200; ++t) {
    mimic::envs::random_actions(env->spec(), rng, actions, 0.1);
    env->step(d, actions);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}
