#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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
