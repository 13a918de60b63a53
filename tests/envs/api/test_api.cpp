#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <vector>
import mimic.core;
import mimic.envs.api;

namespace {

// A 1-D integrator used to test the shared bookkeeping: x += a, reward = -|x|.
class Line final : public mimic::envs::Env {
 public:
  Line() {
    spec_.name = "line";
    spec_.obs_dim = 1;
    spec_.act_dim = 1;
    spec_.nq = 1;
    spec_.nv = 1;
    spec_.act_low = {-1};
    spec_.act_high = {1};
    spec_.max_steps = 3;
  }
  const mimic::envs::EnvSpec& spec() const override { return spec_; }
  void step(mimic::envs::EnvData& d, std::span<const double> a) const override {
    mimic::envs::flag_nonfinite_actions(spec_, d, a);
    for (int i = 0; i < d.n_envs; ++i) {
      if (d.invalid[i]) continue;
      d.qpos[i] += a[i];
      d.obs[i] = d.qpos[i];
      d.reward[i] = -std::abs(d.qpos[i]);
    }
    mimic::envs::finish_step(*this, d);
  }
  void set_state(mimic::envs::EnvData& d, int i, std::span<const double> q, std::span<const double> v,
                 std::span<const double>) const override {
    d.qpos[i] = q[0];
    d.qvel[i] = v[0];
    d.obs[i] = q[0];
  }

 protected:
  void reset_model(mimic::envs::EnvData& d, int i, mimic::core::Rng& rng) const override {
    d.qpos[i] = rng.uniform(-0.1, 0.1);
    d.obs[i] = d.qpos[i];
  }

 private:
  mimic::envs::EnvSpec spec_;
};

}  // namespace

TEST(EnvApi, ResetIsSeededPerEnvAndStepTruncatesAtCap) {
  Line env;
  auto a = env.make_data(4), b = env.make_data(4);
  env.reset(a, 11);
  env.reset(b, 11);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_NE(a.obs[0], a.obs[1]);
  std::vector<double> act(4, 0.5);
  for (int t = 0; t < 3; ++t) env.step(a, act);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(a.truncated[i]);
}

TEST(EnvApi, AutoResetKeepsFinalObservation) {
  Line env;
  auto d = env.make_data(1);
  d.auto_reset = true;
  env.reset(d, 3);
  std::vector<double> act = {0.5};
  for (int t = 0; t < 3; ++t) env.step(d, act);
  EXPECT_EQ(d.elapsed[0], 0);
  EXPECT_NEAR(d.final_obs[0] - d.obs[0], 1.5, 0.2);
}

TEST(EnvApi, NonFiniteActionIsFlaggedAndStateKept) {
  Line env;
  auto d = env.make_data(2);
  env.reset(d, 5);
  const double x1 = d.qpos[1];
  std::vector<double> act = {0.1, std::numeric_limits<double>::quiet_NaN()};
  env.step(d, act);
  EXPECT_FALSE(d.invalid[0]);
  EXPECT_TRUE(d.invalid[1]);
  EXPECT_TRUE(d.terminated[1]);
  EXPECT_EQ(d.qpos[1], x1);
  EXPECT_EQ(d.reward[1], 0.0);
}

TEST(EnvApi, AutoResetKeepsTheFinishingStepsResults) {
  Line env;
  auto d = env.make_data(1);
  d.auto_reset = true;
  env.reset(d, 3);
  std::vector<double> act = {0.5};
  for (int t = 0; t < 3; ++t) env.step(d, act);
  EXPECT_TRUE(d.truncated[0]);
  EXPECT_EQ(d.elapsed[0], 0);
  EXPECT_NEAR(d.reward[0], -std::abs(d.final_obs[0]), 1e-15);
}

namespace {

// Line with a workspace that counts how often it was built.
struct Counter final : mimic::envs::Workspace {
  int steps = 0;
};

class CountingLine final : public mimic::envs::Env {
 public:
  const mimic::envs::EnvSpec& spec() const override { return line_.spec(); }
  void step(mimic::envs::EnvData& d, std::span<const double> a) const override {
    ++static_cast<Counter*>(workspace(d))->steps;
    line_.step(d, a);
  }
  void set_state(mimic::envs::EnvData& d, int i, std::span<const double> q, std::span<const double> v,
                 std::span<const double> x) const override {
    line_.set_state(d, i, q, v, x);
  }
  static int steps(const mimic::envs::EnvData& d) {
    return d.workspace.work ? static_cast<const Counter*>(d.workspace.work.get())->steps : -1;
  }

 protected:
  void reset_model(mimic::envs::EnvData& d, int i, mimic::core::Rng& rng) const override {
    d.qpos[i] = rng.uniform(-0.1, 0.1);
    d.obs[i] = d.qpos[i];
  }
  std::unique_ptr<mimic::envs::Workspace> make_workspace() const override { return std::make_unique<Counter>(); }

 private:
  Line line_;
};

}  // namespace

TEST(EnvApi, ACopyOfEnvDataNeverSharesTheWorkspace) {
  CountingLine env;
  auto d = env.make_data(2);
  ASSERT_EQ(CountingLine::steps(d), 0);  // make_data builds it
  env.reset(d, 3);
  const std::vector<double> act = {0.1, 0.2};
  env.step(d, act);
  EXPECT_EQ(CountingLine::steps(d), 1);
  auto copy = d;  // the state, not the workspace
  EXPECT_EQ(copy.workspace.work, nullptr);
  env.step(copy, act);
  EXPECT_EQ(CountingLine::steps(copy), 1);  // built on the first step, its own
  EXPECT_EQ(CountingLine::steps(d), 1);
  copy = d;  // assignment keeps the target's own workspace
  EXPECT_EQ(CountingLine::steps(copy), 1);
  env.step(copy, act);
  env.step(d, act);
  EXPECT_EQ(copy.qpos, d.qpos);
  EXPECT_EQ(CountingLine::steps(copy), 2);
  // Data of another env (here: one whose make_workspace gives none) is rebuilt for this env.
  Line other;
  auto foreign = other.make_data(2);
  env.reset(foreign, 3);
  env.step(foreign, act);
  EXPECT_EQ(CountingLine::steps(foreign), 1);
}

TEST(EnvApi, SlicesCopyRowsAndAssignSliceWritesThemBack) {
  Line env;
  auto d = env.make_data(5);
  d.auto_reset = true;
  env.reset(d, 9);
  auto part = mimic::envs::slice(d, 1, 3);
  ASSERT_EQ(part.n_envs, 3);
  EXPECT_TRUE(part.auto_reset);
  EXPECT_EQ(part.qpos, std::vector<double>(d.qpos.begin() + 1, d.qpos.begin() + 4));
  EXPECT_EQ(part.rng.size(), 3u);
  EXPECT_EQ(part.rng[0].stream, d.rng[1].stream);
  const std::vector<double> act = {0.5, 0.5, 0.5};
  env.step(part, act);
  mimic::envs::assign_slice(d, 1, part);
  EXPECT_EQ(d.qpos[2], part.qpos[1]);
  EXPECT_EQ(d.elapsed, (std::vector<int>{0, 1, 1, 1, 0}));
  EXPECT_DEATH((void)mimic::envs::slice(d, 4, 2), "slice: envs out of range");
  EXPECT_DEATH(mimic::envs::assign_slice(d, 3, part), "assign_slice: envs out of range");
}
