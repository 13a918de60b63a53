#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "../alloc_counter.h"
#include "../env_test_util.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.reacher;

namespace rc = mimic::envs::reacher;

namespace {

std::unique_ptr<mimic::envs::Env> make(rc::Version version, bool legacy = false) {
  rc::ReacherOptions o;
  o.version = version;
  o.legacy_capsule_inertia = legacy;
  return rc::make_reacher(o);
}

// Hash of a 200-step batched run (8 envs, auto-reset, seeded random actions).
std::uint64_t trajectory_hash(rc::Version version, std::uint64_t seed) {
  auto env = make(version);
  auto d = env->make_data(8);
  d.auto_reset = true;
  env->reset(d, seed);
  mimic::core::Rng rng(seed + 1);
  std::vector<double> actions(8 * 2);
  mimic::core::Hasher h;
  for (int t = 0; t < 200; ++t) {
    mimic::envs::random_actions(env->spec(), rng, actions);
    env->step(d, actions);
    h.update(std::span<const double>(d.obs));
    h.update(std::span<const double>(d.reward));
    h.update(std::span<const double>(d.qpos));
    h.update(std::span<const double>(d.qvel));
  }
  return h.digest();
}

}  // namespace

TEST(ReacherEnv, SpecsFollowGymnasium) {
  auto v5 = make(rc::Version::v5), v4 = make(rc::Version::v4);
  EXPECT_EQ(v5->spec().name, "reacher");
  EXPECT_EQ(v4->spec().name, "reacher-v4");
  EXPECT_EQ(v5->spec().obs_dim, 10);
  EXPECT_EQ(v4->spec().obs_dim, 11);
  EXPECT_EQ(v5->spec().act_dim, 2);
  EXPECT_EQ(v5->spec().max_steps, 50);
  EXPECT_DOUBLE_EQ(v5->spec().dt, 0.02);
  EXPECT_EQ(v5->spec().nq, 4);
}

TEST(ReacherEnv, ResetDistributionMatchesGymnasium) {
  auto env = make(rc::Version::v5);
  constexpr int n = 20000;
  auto d = env->make_data(n);
  env->reset(d, 99);
  double mean_q0 = 0, mean_q1 = 0, mean_gx = 0, mean_gy = 0, mean_r2 = 0, mean_v = 0;
  double max_q = 0, max_v = 0, max_r = 0;
  for (int i = 0; i < n; ++i) {
    const double* q = &d.qpos[i * 4];
    const double* v = &d.qvel[i * 4];
    mean_q0 += q[0] / n;
    mean_q1 += q[1] / n;
    mean_gx += q[2] / n;
    mean_gy += q[3] / n;
    const double r2 = q[2] * q[2] + q[3] * q[3];
    mean_r2 += r2 / n;
    mean_v += v[0] / n;
    max_q = std::max({max_q, std::abs(q[0]), std::abs(q[1])});
    max_v = std::max({max_v, std::abs(v[0]), std::abs(v[1])});
    max_r = std::max(max_r, std::sqrt(r2));
    EXPECT_EQ(v[2], 0.0);
    EXPECT_EQ(v[3], 0.0);
    // The reset observation uses fresh kinematics.
    const double tip_x = 0.1 * std::cos(q[0]) + 0.11 * std::cos(q[0] + q[1]);
    ASSERT_NEAR(d.obs[i * 10 + 8], tip_x - q[2], 1e-15);
    ASSERT_EQ(d.elapsed[i], 0);
  }
  EXPECT_LT(max_q, 0.1);
  EXPECT_GT(max_q, 0.099);
  EXPECT_LT(max_v, 0.005);
  EXPECT_GT(max_v, 0.00499);
  EXPECT_LT(max_r, 0.2);  // goal strictly inside the disc
  EXPECT_GT(max_r, 0.199);
  // Uniform on [-0.1, 0.1]: sd of the mean 0.058/sqrt(n) = 4e-4; uniform disc: E r^2 = 0.02.
  EXPECT_NEAR(mean_q0, 0.0, 0.002);
  EXPECT_NEAR(mean_q1, 0.0, 0.002);
  EXPECT_NEAR(mean_gx, 0.0, 0.003);
  EXPECT_NEAR(mean_gy, 0.0, 0.003);
  EXPECT_NEAR(mean_r2, 0.02, 0.0005);
  EXPECT_NEAR(mean_v, 0.0, 1e-4);
}

TEST(ReacherEnv, RewardsInfoAndTruncation) {
  auto v5 = make(rc::Version::v5), v4 = make(rc::Version::v4);
  auto d5 = v5->make_data(1), d4 = v4->make_data(1);
  v5->reset(d5, 5);
  v4->reset(d4, 5);
  EXPECT_EQ(d4.obs[10], 0.0);
  const std::vector<double> a = {1.7, -0.4};  // |a0| > 1: clamped torque, raw ctrl cost
  for (int t = 0; t < 50; ++t) {
    const double pre = std::hypot(d4.obs[8], d4.obs[9]);
    v5->step(d5, a);
    v4->step(d4, a);
    EXPECT_EQ(d5.qpos, d4.qpos);
    const double post = std::hypot(d5.obs[8], d5.obs[9]);
    EXPECT_DOUBLE_EQ(d5.reward_terms[0], -post);
    EXPECT_DOUBLE_EQ(d5.reward_terms[1], -(1.7 * 1.7 + 0.4 * 0.4));
    EXPECT_DOUBLE_EQ(d5.reward[0], d5.reward_terms[0] + d5.reward_terms[1]);
    EXPECT_DOUBLE_EQ(d4.reward_terms[0], -pre);
    EXPECT_DOUBLE_EQ(d5.distance[0], post);
    EXPECT_EQ(d5.success[0], post < 0.1 ? 1 : 0);
    EXPECT_FALSE(d5.terminated[0]);
    EXPECT_EQ(d5.truncated[0], t == 49 ? 1 : 0);
  }
}

TEST(ReacherEnv, LegacyInertiaChangesTheDynamicsSlightly) {
  auto exact = make(rc::Version::v4, false), legacy = make(rc::Version::v4, true);
  auto de = exact->make_data(1), dl = legacy->make_data(1);
  exact->reset(de, 1);
  legacy->reset(dl, 1);
  ASSERT_EQ(de.qpos, dl.qpos);
  const std::vector<double> a = {0.5, -0.5};
  exact->step(de, a);
  legacy->step(dl, a);
  EXPECT_NE(de.qvel[0], dl.qvel[0]);
  EXPECT_NEAR(de.qvel[0], dl.qvel[0], 1e-3);
}

TEST(ReacherEnv, NonFiniteActionKeepsStateAndFlags) {
  auto env = make(rc::Version::v5);
  auto d = env->make_data(2);
  env->reset(d, 3);
  const auto qpos = d.qpos, qvel = d.qvel, obs = d.obs;
  const std::vector<double> a = {0.2, 0.1, std::numeric_limits<double>::quiet_NaN(), 0.0};
  env->step(d, a);
  EXPECT_FALSE(d.invalid[0]);
  EXPECT_TRUE(d.invalid[1]);
  EXPECT_TRUE(d.terminated[1]);
  EXPECT_EQ(d.reward[1], 0.0);
  for (int k = 4; k < 8; ++k) {
    EXPECT_EQ(d.qpos[k], qpos[k]);
    EXPECT_EQ(d.qvel[k], qvel[k]);
  }
  for (int k = 10; k < 20; ++k) EXPECT_EQ(d.obs[k], obs[k]);
  const std::vector<double> inf = {std::numeric_limits<double>::infinity(), 0.0, 0.0, 0.0};
  env->step(d, inf);
  EXPECT_TRUE(d.invalid[0]);
  EXPECT_FALSE(d.invalid[1]);  // a finite action after an invalid one steps normally
}

TEST(ReacherEnv, BlowUpIsFlaggedNotPropagated) {
  auto env = make(rc::Version::v5);
  auto d = env->make_data(1);
  env->reset(d, 3);
  const std::vector<double> qpos = {0.1, 0.2, 0.05, 0.05}, qvel = {1e200, -1e200, 0.0, 0.0};
  env->set_state(d, 0, qpos, qvel);
  env->step(d, std::vector<double>{0.0, 0.0});
  EXPECT_TRUE(d.invalid[0]);
  EXPECT_TRUE(d.terminated[0]);
  EXPECT_EQ(d.qpos[0], 0.1);
  EXPECT_EQ(d.qvel[0], 1e200);
  for (const double x : d.obs) EXPECT_TRUE(std::isfinite(x));
}

TEST(ReacherEnv, BatchedEnvEqualsTheSameEnvAlone) {
  auto env = make(rc::Version::v4);
  auto batch = env->make_data(64);
  batch.auto_reset = true;
  env->reset(batch, 77);
  const int i = 37;
  auto alone = env->make_data(1);
  alone.auto_reset = true;
  alone.rng[0] = mimic::core::Rng(77).split(i).state();
  env->reset_env(alone, 0);
  mimic::core::Rng rng(5);
  std::vector<double> actions(64 * 2);
  for (int t = 0; t < 120; ++t) {  // crosses two auto-resets
    mimic::envs::random_actions(env->spec(), rng, actions);
    env->step(batch, actions);
    env->step(alone, std::span<const double>(&actions[i * 2], 2));
    for (int k = 0; k < 11; ++k) ASSERT_EQ(batch.obs[i * 11 + k], alone.obs[k]) << "t=" << t;
    for (int k = 0; k < 4; ++k) ASSERT_EQ(batch.qvel[i * 4 + k], alone.qvel[k]);
    ASSERT_EQ(batch.reward[i], alone.reward[0]);
    ASSERT_EQ(batch.truncated[i], alone.truncated[0]);
  }
}

// One test, two processes: the child (this binary rerun on this test alone) prints its hash and stops.
TEST(ReacherEnv, SameSeedSameHashInTwoProcesses) {
  const std::uint64_t here = trajectory_hash(rc::Version::v5, 123);
  const auto child = envtest::hash_in_child_process(here);
  if (!child) return;
  EXPECT_EQ(*child, here);
  EXPECT_EQ(here, trajectory_hash(rc::Version::v5, 123));
  EXPECT_NE(here, trajectory_hash(rc::Version::v5, 124));
}

TEST(ReacherEnv, StepLoopDoesNotAllocate) {
  auto env = make(rc::Version::v5);
  auto d = env->make_data(16);
  d.auto_reset = true;
  env->reset(d, 1);
  mimic::core::Rng rng(2);
  std::vector<double> actions(16 * 2);
  env->step(d, actions);  // warm-up: Bullet sizes its scratch arrays on first use
  g_allocations = 0;
  g_counting = true;
  for (int t = 0; t < 120; ++t) {
    mimic::envs::random_actions(env->spec(), rng, actions);
    env->step(d, actions);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}
