// The ManiSkill envs' contract: names, spaces, reset distribution, observation layout, episode
// bookkeeping, determinism and invalid actions.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <span>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.maniskill;
import mimic.physics.bullet;

namespace ms = mimic::envs::maniskill;
namespace bt = mimic::physics::bullet;
using mimic::envs::EnvData;

namespace {

std::unique_ptr<mimic::envs::Env> make(ms::Task task, ms::ControlMode mode,
                                       ms::RewardMode reward = ms::RewardMode::normalized_dense) {
  ms::ManiSkillOptions o;
  o.task = task;
  o.control_mode = mode;
  o.reward_mode = reward;
  return ms::make_maniskill_env(o);
}

// The full state of env 0: the rest pose with a cube and goal.
void place(const mimic::envs::Env& env, EnvData& d, const std::array<double, 7>& cube, const bt::Vec3& goal,
           const std::array<double, 9>& qpos = bt::kPandaRest) {
  std::vector<double> q(ms::kNq, 0.0), v(ms::kNv, 0.0), aux(ms::kAuxDim, 0.0);
  for (int k = 0; k < 9; ++k) q[k] = qpos[k];
  for (int k = 0; k < 7; ++k) q[ms::kQCube + k] = cube[k];
  for (int k = 0; k < 3; ++k) aux[ms::kAuxGoal + k] = goal[k];
  env.set_state(d, 0, q, v, aux);
}

}  // namespace

TEST(ManiSkillSpec, NamesAsManiSkillUsersTypeThem) {
  EXPECT_EQ(ms::parse_task("PushCube-v1"), ms::Task::push_cube);
  EXPECT_EQ(ms::parse_task("pushcube"), ms::Task::push_cube);
  EXPECT_EQ(ms::parse_task("PickCube-v1"), ms::Task::pick_cube);
  EXPECT_EQ(ms::parse_task("pickcube-V1"), ms::Task::pick_cube);
  EXPECT_FALSE(ms::parse_task("StackCube-v1").has_value());
  for (const std::string& m : ms::control_mode_names()) EXPECT_EQ(ms::control_mode_name(*ms::parse_control_mode(m)), m);
  EXPECT_FALSE(ms::parse_control_mode("pd_ee_pose").has_value());
  EXPECT_EQ(ms::parse_reward_mode("dense"), ms::RewardMode::dense);
  EXPECT_EQ(ms::ManiSkillOptions{}.reward_mode, ms::RewardMode::normalized_dense);
  EXPECT_EQ(ms::ManiSkillOptions{}.control_mode, ms::ControlMode::pd_joint_delta_pos);  // ManiSkill's default
}

// docs/manipulation.md Part B §4.2 (measured): 35 / 42 for every mode here; actions 4, 7, 8, 8.
TEST(ManiSkillSpec, SpacesPerMode) {
  for (ms::Task t : {ms::Task::push_cube, ms::Task::pick_cube}) {
    for (ms::ControlMode m : {ms::ControlMode::pd_ee_delta_pos, ms::ControlMode::pd_ee_delta_pose,
                              ms::ControlMode::pd_joint_delta_pos, ms::ControlMode::pd_joint_pos}) {
      auto env = make(t, m);
      const auto& s = env->spec();
      EXPECT_EQ(s.obs_dim, t == ms::Task::push_cube ? 35 : 42);
      EXPECT_EQ(s.act_dim, m == ms::ControlMode::pd_ee_delta_pos ? 4 : m == ms::ControlMode::pd_ee_delta_pose ? 7 : 8);
      EXPECT_EQ(s.max_steps, 50);
      EXPECT_DOUBLE_EQ(s.dt, 0.05);
      EXPECT_EQ(s.act_low.back(), -1.0);
      EXPECT_EQ(s.act_high.back(), 1.0);
      if (m == ms::ControlMode::pd_joint_pos) {
        EXPECT_DOUBLE_EQ(s.act_low[3], -3.0718);
        EXPECT_DOUBLE_EQ(s.act_high[5], 3.7525);
      } else {
        EXPECT_EQ(s.act_low[0], -1.0);
      }
    }
  }
}

// ManiSkill's reset distribution (docs/manipulation.md Part A §4, Part B §3).
TEST(ManiSkillEnv, ResetDistribution) {
  for (ms::Task t : {ms::Task::push_cube, ms::Task::pick_cube}) {
    auto env = make(t, ms::ControlMode::pd_ee_delta_pos);
    auto d = env->make_data(400);
    env->reset(d, 7);
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < d.n_envs; ++i) {
      const double* q = &d.qpos[i * ms::kNq];
      const double* aux = &d.aux[i * ms::kAuxDim];
      for (int k = 0; k < 7; ++k) {
        sum += q[k] - bt::kPandaRest[k];
        sum2 += (q[k] - bt::kPandaRest[k]) * (q[k] - bt::kPandaRest[k]);
      }
      EXPECT_EQ(q[7], 0.04);
      EXPECT_EQ(q[8], 0.04);
      EXPECT_LE(std::abs(q[ms::kQCube]), 0.1);
      EXPECT_LE(std::abs(q[ms::kQCube + 1]), 0.1);
      EXPECT_EQ(q[ms::kQCube + 2], 0.02);
      if (t == ms::Task::push_cube) {
        EXPECT_EQ(q[ms::kQCubeQuat], 1.0);
        EXPECT_DOUBLE_EQ(aux[0], q[ms::kQCube] + 0.2);
        EXPECT_EQ(aux[1], q[ms::kQCube + 1]);
        EXPECT_EQ(aux[2], 0.001);
      } else {
        EXPECT_GE(q[ms::kQCubeQuat], 0.0);
        EXPECT_EQ(q[ms::kQCubeQuat + 1], 0.0);
        EXPECT_EQ(q[ms::kQCubeQuat + 2], 0.0);
        EXPECT_GE(aux[2], 0.02);
        EXPECT_LE(aux[2], 0.32);
        EXPECT_LE(std::abs(aux[0]), 0.1);
      }
      for (int k = 0; k < 9; ++k) EXPECT_EQ(d.obs[i * env->spec().obs_dim + k], q[k]);
    }
    const double n = 7.0 * d.n_envs, mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 0.003);
    EXPECT_NEAR(sd, 0.02, 0.002);
  }
}

// docs/manipulation.md Part B §4.3: the noiseless 42-vector with seed 0's cube and goal, as ManiSkill printed it.
TEST(ManiSkillEnv, PickCubeObservationLayout) {
  auto env = make(ms::Task::pick_cube, ms::ControlMode::pd_ee_delta_pos);
  auto d = env->make_data(1);
  env->reset(d, 0);
  place(*env, d, {-0.00075, 0.05364, 0.02, 0.56876, 0.0, 0.0, 0.8225}, {0.02682, -0.00198, 0.28893});
  const std::vector<double> expect{0,        0.3927,  0,        -1.9635, 0,        2.35619, 0.7854, 0.04, 0.04,
                                   0,        0,       0,        0,       0,        0,       0,      0,    0,
                                   0,        0.00001, 0,        0.16978, 0,        1,       0,      0,    0.02682,
                                   -0.00198, 0.28893, -0.00075, 0.05364, 0.02,     0.56876, 0,      0,    0.8225,
                                   -0.00076, 0.05364, -0.14978, 0.02756, -0.05563, 0.26893};
  ASSERT_EQ(env->spec().obs_dim, 42);
  for (int k = 0; k < 42; ++k) EXPECT_NEAR(d.obs[k], expect[k], 1e-5) << "index " << k;
}

TEST(ManiSkillEnv, PushCubeObservationLayout) {
  auto env = make(ms::Task::push_cube, ms::ControlMode::pd_ee_delta_pos);
  auto d = env->make_data(1);
  env->reset(d, 0);
  place(*env, d, {0.08, -0.06, 0.02, 1, 0, 0, 0}, {0.28, -0.06, 0.001});
  const double tcp[7] = {0.000013, 0.0, 0.169782, 0.0, 1.0, 0.0, 0.0};
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(d.obs[18 + k], tcp[k], 1e-6) << k;
  EXPECT_EQ(d.obs[25], 0.28);
  EXPECT_EQ(d.obs[27], 0.001);
  EXPECT_EQ(d.obs[28], 0.08);
  EXPECT_EQ(d.obs[31], 1.0);
}

// Gravity is off on the robot: a zero EE action holds the TCP (docs/manipulation.md Part A §11, item 5; ManiSkill: 2e-7
// m).
TEST(ManiSkillEnv, ZeroActionHoldsTheTcp) {
  auto env = make(ms::Task::push_cube, ms::ControlMode::pd_ee_delta_pos);
  auto d = env->make_data(1);
  env->reset(d, 3);
  const std::vector<double> before(d.obs.begin() + 18, d.obs.begin() + 21);
  const std::vector<double> a{0.0, 0.0, 0.0, 1.0};
  for (int t = 0; t < 50; ++t) env->step(d, a);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(d.obs[18 + k], before[k], 1e-4);
}

// Episodes: truncated at max_episode_steps (overridable), terminated = success; rewards per mode.
TEST(ManiSkillEnv, TimeLimitAndRewardModes) {
  ms::ManiSkillOptions o;
  o.task = ms::Task::push_cube;
  o.control_mode = ms::ControlMode::pd_ee_delta_pos;
  o.max_steps = 7;
  auto env = ms::make_maniskill_env(o);
  auto d = env->make_data(1);
  env->reset(d, 1);
  const std::vector<double> a{0.0, 0.0, 0.0, -1.0};
  for (int t = 0; t < 7; ++t) {
    EXPECT_FALSE(d.truncated[0]);
    env->step(d, a);
  }
  EXPECT_TRUE(d.truncated[0]);
  EXPECT_EQ(d.elapsed[0], 7);
  for (ms::Task task : {ms::Task::push_cube, ms::Task::pick_cube}) {
    auto dense = make(task, ms::ControlMode::pd_ee_delta_pos, ms::RewardMode::dense);
    auto norm = make(task, ms::ControlMode::pd_ee_delta_pos, ms::RewardMode::normalized_dense);
    auto sparse = make(task, ms::ControlMode::pd_ee_delta_pos, ms::RewardMode::sparse);
    auto d1 = dense->make_data(2), d2 = norm->make_data(2), d3 = sparse->make_data(2);
    dense->reset(d1, 4);
    norm->reset(d2, 4);
    sparse->reset(d3, 4);
    const std::vector<double> b{0.3, -0.2, -0.5, 1.0, -0.1, 0.4, -0.6, -1.0};
    dense->step(d1, b);
    norm->step(d2, b);
    sparse->step(d3, b);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GT(d1.reward[i], 0.0);
      EXPECT_DOUBLE_EQ(d2.reward[i], d1.reward[i] / (task == ms::Task::push_cube ? 4.0 : 5.0));
      EXPECT_EQ(d3.reward[i], d3.success[i] ? 1.0 : 0.0);
      EXPECT_EQ(d1.terminated[i], d1.success[i]);
    }
  }
}

// A snapshot (a copy of EnvData) steps bitwise like the original, and env 1 of a batch bitwise
// like the same state alone (set_state into a one-env EnvData): the shared Bullet world carries
// nothing from one env or step to the next.
TEST(ManiSkillEnv, SnapshotsAndBatchesAreDeterministic) {
  auto env = make(ms::Task::pick_cube, ms::ControlMode::pd_ee_delta_pose);
  auto d = env->make_data(3);
  env->reset(d, 11);
  mimic::core::Rng rng(5);
  std::vector<double> a(3 * 7);
  for (int t = 0; t < 8; ++t) {
    for (double& x : a) x = rng.uniform(-1.0, 1.0);
    env->step(d, a);
  }
  EnvData copy = d;
  auto single = env->make_data(1);
  env->set_state(single, 0, std::span<const double>(&d.qpos[ms::kNq], ms::kNq),
                 std::span<const double>(&d.qvel[ms::kNv], ms::kNv),
                 std::span<const double>(&d.aux[ms::kAuxDim], ms::kAuxDim));
  for (int t = 0; t < 6; ++t) {
    for (double& x : a) x = rng.uniform(-1.0, 1.0);
    env->step(d, a);
    env->step(copy, a);
    env->step(single, std::span<const double>(&a[7], 7));
  }
  double copy_diff = 0.0, single_diff = 0.0;
  for (std::size_t k = 0; k < d.qpos.size(); ++k) copy_diff = std::max(copy_diff, std::abs(d.qpos[k] - copy.qpos[k]));
  for (std::size_t k = 0; k < d.qvel.size(); ++k) copy_diff = std::max(copy_diff, std::abs(d.qvel[k] - copy.qvel[k]));
  for (int k = 0; k < ms::kNq; ++k) single_diff = std::max(single_diff, std::abs(single.qpos[k] - d.qpos[ms::kNq + k]));
  for (int k = 0; k < 42; ++k) single_diff = std::max(single_diff, std::abs(single.obs[k] - d.obs[42 + k]));
  EXPECT_EQ(copy_diff, 0.0);
  EXPECT_EQ(single_diff, 0.0);
  EXPECT_EQ(d.obs, copy.obs);
}

// A non-finite action leaves the state untouched and ends the episode.
TEST(ManiSkillEnv, NonFiniteActionIsInvalid) {
  auto env = make(ms::Task::push_cube, ms::ControlMode::pd_ee_delta_pos);
  auto d = env->make_data(2);
  env->reset(d, 2);
  const std::vector<double> before = d.qpos;
  std::vector<double> a{0.1, 0.0, 0.0, 1.0, NAN, 0.0, 0.0, 1.0};
  env->step(d, a);
  EXPECT_FALSE(d.invalid[0]);
  EXPECT_TRUE(d.invalid[1]);
  EXPECT_TRUE(d.terminated[1]);
  for (int k = 0; k < ms::kNq; ++k) EXPECT_EQ(d.qpos[ms::kNq + k], before[ms::kNq + k]);
}
