// A 2-D point that moves by 0.1·clip(a, −1, 1) per step towards the origin target; shared by the
// learner tests (include "../common/fake_env.h"). Success: distance < 0.1 at the current state;
// terminated when distance < terminate_radius (off by default, like Reacher).
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>
import mimic.core;
import mimic.envs.api;

namespace fake {

class Point final : public mimic::envs::Env {
 public:
  explicit Point(int max_steps = 30, double terminate_radius = 0.0) : terminate_(terminate_radius) {
    spec_.name = "fake-point";
    spec_.obs_dim = 2;
    spec_.act_dim = 2;
    spec_.nq = 2;
    spec_.nv = 2;
    spec_.act_low = {-1, -1};
    spec_.act_high = {1, 1};
    spec_.max_steps = max_steps;
  }
  const mimic::envs::EnvSpec& spec() const override { return spec_; }
  void step(mimic::envs::EnvData& d, std::span<const double> a) const override {
    mimic::envs::flag_nonfinite_actions(spec_, d, a);
    for (int i = 0; i < d.n_envs; ++i) {
      if (d.invalid[i]) continue;
      for (int k = 0; k < 2; ++k) d.qpos[i * 2 + k] += 0.1 * std::clamp(a[i * 2 + k], -1.0, 1.0);
      update(d, i);
      d.reward[i] = -d.distance[i];
      d.terminated[i] = d.distance[i] < terminate_ ? 1 : 0;
    }
    mimic::envs::finish_step(*this, d);
  }
  void set_state(mimic::envs::EnvData& d, int i, std::span<const double> q, std::span<const double>,
                 std::span<const double>) const override {
    d.qpos[i * 2] = q[0];
    d.qpos[i * 2 + 1] = q[1];
    update(d, i);
  }

 protected:
  void reset_model(mimic::envs::EnvData& d, int i, mimic::core::Rng& rng) const override {
    d.qpos[i * 2] = rng.uniform(-1, 1);
    d.qpos[i * 2 + 1] = rng.uniform(-1, 1);
    update(d, i);
  }

 private:
  static void update(mimic::envs::EnvData& d, int i) {
    d.obs[i * 2] = d.qpos[i * 2];
    d.obs[i * 2 + 1] = d.qpos[i * 2 + 1];
    d.distance[i] = std::hypot(d.qpos[i * 2], d.qpos[i * 2 + 1]);
    d.success[i] = d.distance[i] < 0.1 ? 1 : 0;
  }
  mimic::envs::EnvSpec spec_;
  double terminate_;
};

// Proportional expert a = clip(−4·x); counts its calls so tests can check "relabel once".
class PointExpert final : public mimic::envs::Expert {
 public:
  void prepare(int n_envs, std::uint64_t) override {
    calls.assign(n_envs, 0);
    begins.assign(n_envs, 0);
  }
  void begin_episode(int i, std::span<const double>) override { ++begins[i]; }
  void act(int i, std::span<const double> obs, std::span<double> action) override {
    ++calls[i];
    for (int k = 0; k < 2; ++k) action[k] = std::clamp(-4.0 * obs[k], -1.0, 1.0);
  }
  std::vector<int> calls;
  std::vector<int> begins;
};

}  // namespace fake
