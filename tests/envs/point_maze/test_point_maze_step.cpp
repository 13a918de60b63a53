#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "../env_test_util.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.point_maze;

namespace pm = mimic::envs::point_maze;
using mimic::envs::EnvData;

namespace {

pm::PointMazeOptions opts(pm::MazeId id) {
  pm::PointMazeOptions o;
  o.maze = id;
  return o;
}

bool same_bits(std::span<const double> a, std::span<const double> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Strong random actions (beyond the clip half the time) so the balls hit walls often.
void actions_for(mimic::core::Rng& rng, std::vector<double>& a) {
  for (double& v : a) v = 3.0 * rng.uniform() - 1.5;
}

}  // namespace

TEST(PointMazeEnv, StepClipsActionAndVelocityThenIntegrates) {
  pm::PointMazeEnv env(opts(pm::MazeId::open));
  auto d = env.make_data(1);
  env.reset(d, 0);
  const std::vector<double> q = {0.0, 0.0}, v = {7.0, -9.0};
  env.set_state(d, 0, q, v);
  EXPECT_EQ(d.qvel[0], 7.0);  // set_state does not clip; step does
  const std::vector<double> a = {5.0, -0.3};
  env.step(d, a);
  const double vx = (5.0 + 0.23873241463784298 * 1.0) / 1.0023873241463783;
  const double vy = (-5.0 + 0.23873241463784298 * -0.3) / 1.0023873241463783;
  EXPECT_NEAR(d.qvel[0], vx, 2e-6);
  EXPECT_NEAR(d.qvel[1], vy, 2e-6);
  EXPECT_NEAR(d.qpos[0], 0.01 * vx, 1e-7);
  EXPECT_NEAR(d.qpos[1], 0.01 * vy, 1e-7);
  EXPECT_GT(d.qvel[0], 5.0);  // observed speed can exceed the clip
}

TEST(PointMazeEnv, SparseAndDenseRewardsAndSuccess) {
  for (pm::RewardType type : {pm::RewardType::sparse, pm::RewardType::dense}) {
    pm::PointMazeOptions o = opts(pm::MazeId::open);
    o.reward_type = type;
    pm::PointMazeEnv env(o);
    auto d = env.make_data(1);
    env.reset(d, 0);
    const std::vector<double> q = {0.0, 0.0}, v = {0.0, 0.0}, goal = {0.3, 0.0};
    env.set_state(d, 0, q, v, goal);
    const std::vector<double> a = {0.0, 0.0};
    env.step(d, a);
    EXPECT_NEAR(d.distance[0], 0.3, 1e-12);
    EXPECT_TRUE(d.success[0]);
    EXPECT_EQ(d.reward_terms[0], 1.0);
    EXPECT_NEAR(d.reward_terms[1], std::exp(-0.3), 1e-12);
    EXPECT_EQ(d.reward[0], type == pm::RewardType::sparse ? 1.0 : d.reward_terms[1]);
    EXPECT_FALSE(d.terminated[0]);  // continuing task by default
    const std::vector<double> far = {1.0, 0.0};
    env.set_state(d, 0, q, v, far);
    env.step(d, a);
    EXPECT_FALSE(d.success[0]);
    EXPECT_EQ(d.reward[0], type == pm::RewardType::sparse ? 0.0 : std::exp(-d.distance[0]));
  }
}

TEST(PointMazeEnv, EpisodicTaskTerminatesOnSuccessContinuingTaskDoesNot) {
  pm::PointMazeOptions o = opts(pm::MazeId::open);
  o.continuing_task = false;
  pm::PointMazeEnv env(o);
  auto d = env.make_data(1);
  env.reset(d, 0);
  const std::vector<double> q = {0.0, 0.0}, v = {0.0, 0.0}, goal = {0.5, 0.0};
  env.set_state(d, 0, q, v, goal);
  const std::vector<double> a = {1.0, 0.0};
  int steps = 0;
  while (!d.terminated[0] && steps < 100) {
    env.step(d, a);
    ++steps;
  }
  EXPECT_TRUE(d.terminated[0]);
  EXPECT_TRUE(d.success[0]);
  EXPECT_LE(d.distance[0], 0.45);
  EXPECT_GT(steps, 1);
}

// continuing_task + reset_target: a new goal > 0.45 from the ball; the step's desired_goal is stale.

// continuing_task + reset_target: a new goal > 0.45 from the ball; the step's desired_goal is stale.
TEST(PointMazeEnv, ResetTargetDrawsANewGoalAndReturnsTheStaleOne) {
  pm::PointMazeOptions o = opts(pm::MazeId::open);
  o.reset_target = true;
  pm::PointMazeEnv env(o);
  auto d = env.make_data(1);
  env.reset(d, 3);
  const std::vector<double> q = {0.0, 0.0}, v = {0.0, 0.0}, goal = {0.1, 0.1};
  env.set_state(d, 0, q, v, goal);
  const std::vector<double> a = {0.0, 0.0};
  env.step(d, a);
  EXPECT_TRUE(d.success[0]);
  EXPECT_EQ(d.reward[0], 1.0);
  EXPECT_EQ(env.obs(d, 0)[6], 0.1);  // stale desired_goal in this step's observation
  const pm::Xy g = env.goal(d, 0);
  EXPECT_GT(std::hypot(g.x - d.qpos[0], g.y - d.qpos[1]), 0.45);
  env.step(d, a);
  EXPECT_EQ(env.obs(d, 0)[6], g.x);
  // Without reset_target the goal never moves.
  pm::PointMazeEnv keep(opts(pm::MazeId::open));
  auto k = keep.make_data(1);
  keep.reset(k, 3);
  keep.set_state(k, 0, q, v, goal);
  keep.step(k, a);
  keep.step(k, a);
  EXPECT_EQ(keep.goal(k, 0).x, 0.1);
}

TEST(PointMazeEnv, TruncatesAtTheCapAndAutoResets) {
  pm::PointMazeEnv env(opts(pm::MazeId::umaze));
  auto d = env.make_data(2);
  d.auto_reset = true;
  env.reset(d, 1);
  std::vector<double> a(4, 0.0);
  for (int t = 0; t < 299; ++t) env.step(d, a);
  EXPECT_FALSE(d.truncated[0]);
  const double before = d.qpos[0];
  env.step(d, a);
  EXPECT_TRUE(d.truncated[0]);
  EXPECT_TRUE(d.truncated[1]);
  EXPECT_EQ(d.elapsed[0], 0);
  EXPECT_EQ(d.final_obs[0], before);
  EXPECT_NE(d.qpos[0], before);  // a new start
}

TEST(PointMazeEnv, NonFiniteActionsAreFlaggedAndLeaveTheStateAlone) {
  pm::PointMazeEnv env(opts(pm::MazeId::medium));
  auto d = env.make_data(3), ref = env.make_data(3);
  env.reset(d, 8);
  env.reset(ref, 8);
  std::vector<double> a = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
  env.step(d, a);
  env.step(ref, a);
  const std::vector<double> q1(d.qpos.begin() + 2, d.qpos.begin() + 4), o1(env.obs(d, 1).begin(), env.obs(d, 1).end());
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    std::vector<double> b = {0.2, -0.4, bad, 0.0, -0.7, 0.1};
    std::vector<double> good = {0.2, -0.4, 0.0, 0.0, -0.7, 0.1};
    env.step(d, b);
    env.step(ref, good);
    EXPECT_TRUE(d.invalid[1]);
    EXPECT_TRUE(d.terminated[1]);
    EXPECT_EQ(d.reward[1], 0.0);
    EXPECT_TRUE(same_bits(std::span(d.qpos).subspan(2, 2), q1));
    EXPECT_TRUE(same_bits(env.obs(d, 1), o1));
    // The other envs step exactly as they would have.
    EXPECT_FALSE(d.invalid[0]);
    EXPECT_TRUE(same_bits(env.obs(d, 0), env.obs(ref, 0)));
    EXPECT_TRUE(same_bits(env.obs(d, 2), env.obs(ref, 2)));
  }
  // Huge finite actions are just clipped.
  std::vector<double> huge = {1e300, -1e300, 1.0, -1.0, 0.0, 0.0}, unit = {1.0, -1.0, 1.0, -1.0, 0.0, 0.0};
  env.reset(d, 2);
  env.reset(ref, 2);
  env.step(d, huge);
  env.step(ref, unit);
  EXPECT_TRUE(same_bits(d.obs, ref.obs));
}

// Env i of a batch is bitwise the env alone, seeded with the batch's stream i.
TEST(PointMazeEnv, BatchIsBitwiseTheEnvsAlone) {
  for (pm::MazeId id : {pm::MazeId::umaze, pm::MazeId::medium, pm::MazeId::large}) {
    pm::PointMazeEnv env(opts(id));
    const int n = 12, steps = 700;
    auto batch = env.make_data(n);
    batch.auto_reset = true;
    env.reset(batch, 2024);
    std::vector<EnvData> alone;
    for (int i = 0; i < n; ++i) {
      alone.push_back(env.make_data(1));
      alone.back().auto_reset = true;
      alone.back().rng[0] = mimic::core::Rng(2024).split(static_cast<std::uint64_t>(i)).state();
      env.reset_env(alone.back(), 0);
    }
    mimic::core::Rng rng(1);
    std::vector<double> a(2 * n);
    for (int t = 0; t < steps; ++t) {
      actions_for(rng, a);
      env.step(batch, a);
      for (int i = 0; i < n; ++i) {
        env.step(alone[i], std::span<const double>(a).subspan(2 * i, 2));
        ASSERT_TRUE(same_bits(env.obs(batch, i), env.obs(alone[i], 0))) << "env " << i << " step " << t;
        ASSERT_EQ(batch.reward[i], alone[i].reward[0]);
        ASSERT_EQ(batch.truncated[i], alone[i].truncated[0]);
      }
    }
  }
}

// EnvData is a complete snapshot: a copy continues bitwise like the original, even with other
// data stepped in between (the Box2D worlds are only a cache), and set_state from recorded
// qpos/qvel replays a trajectory exactly, wall contacts included.

// EnvData is a complete snapshot: a copy continues bitwise like the original, even with other
// data stepped in between (the Box2D worlds are only a cache), and set_state from recorded
// qpos/qvel replays a trajectory exactly, wall contacts included.
TEST(PointMazeEnv, SnapshotsAndSetStateReplayExactly) {
  pm::PointMazeEnv env(opts(pm::MazeId::medium));
  auto d = env.make_data(4);
  env.reset(d, 77);
  mimic::core::Rng rng(3);
  std::vector<double> a(8);
  for (int t = 0; t < 150; ++t) {
    actions_for(rng, a);
    env.step(d, a);
  }
  EnvData copy = d;
  auto other = env.make_data(4);
  env.reset(other, 1);
  std::vector<std::vector<double>> recorded_actions;
  std::vector<std::vector<double>> recorded_qpos;
  const std::vector<double> q0 = d.qpos, v0 = d.qvel, g0 = d.aux;
  for (int t = 0; t < 300; ++t) {
    actions_for(rng, a);
    recorded_actions.push_back(a);
    env.step(d, a);
    env.step(other, a);  // thrash the worlds' cache
    env.step(copy, a);
    recorded_qpos.push_back(d.qpos);
    ASSERT_TRUE(same_bits(d.obs, copy.obs)) << "step " << t;
  }
  auto replay = env.make_data(4);
  env.reset(replay, 555);
  for (int i = 0; i < 4; ++i) {
    env.set_state(replay, i, std::span(q0).subspan(2 * i, 2), std::span(v0).subspan(2 * i, 2),
                  std::span(g0).subspan(2 * i, 2));
  }
  for (int t = 0; t < 300; ++t) {
    env.step(replay, recorded_actions[t]);
    ASSERT_TRUE(same_bits(replay.qpos, recorded_qpos[t])) << "step " << t;
  }
}

namespace {

std::uint64_t trajectory_hash(std::uint64_t seed) {
  pm::PointMazeEnv env(opts(pm::MazeId::large));
  auto d = env.make_data(8);
  d.auto_reset = true;
  env.reset(d, seed);
  mimic::core::Rng rng(seed + 1);
  std::vector<double> a(16);
  mimic::core::Hasher h;
  for (int t = 0; t < 1000; ++t) {
    actions_for(rng, a);
    env.step(d, a);
    h.update(std::span<const double>(d.obs));
    h.update(std::span<const double>(d.reward));
    h.update(std::span<const double>(d.aux));
  }
  return h.digest();
}

}  // namespace

// One test, two processes: the child (this binary rerun on this test alone) prints its hash and stops.
TEST(PointMazeEnv, SameSeedSameHashInTwoProcesses) {
  const std::uint64_t here = trajectory_hash(42);
  const auto child = envtest::hash_in_child_process(here);
  if (!child) return;
  EXPECT_EQ(*child, here);
  EXPECT_EQ(here, trajectory_hash(42));
  EXPECT_NE(here, trajectory_hash(43));
}

// The Env is shared read-only: two threads stepping their own EnvData at the same time get
// exactly what one thread gets stepping them in turn.
TEST(PointMazeEnv, ConcurrentStepsOnOneEnvAreIndependent) {
  pm::PointMazeEnv env(opts(pm::MazeId::medium));
  auto run = [&](std::uint64_t seed, std::vector<double>& out) {
    auto d = env.make_data(8);
    d.auto_reset = true;
    env.reset(d, seed);
    mimic::core::Rng rng(seed);
    std::vector<double> a(16);
    for (int t = 0; t < 3000; ++t) {
      actions_for(rng, a);
      env.step(d, a);
    }
    out = d.obs;
  };
  std::vector<double> seq_a, seq_b, par_a, par_b;
  run(1, seq_a);
  run(2, seq_b);
  std::thread ta([&] { run(1, par_a); });
  std::thread tb([&] { run(2, par_b); });
  ta.join();
  tb.join();
  EXPECT_TRUE(same_bits(seq_a, par_a));
  EXPECT_TRUE(same_bits(seq_b, par_b));
}
