module;
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
module mimic.envs.inverted_pendulum;
import mimic.core;
import mimic.envs.api;
import mimic.physics.bullet;

namespace mimic::envs::inverted_pendulum {
namespace {

constexpr int kNq = 2;  // slider, hinge

// The Bullet articulation one EnvData steps on. Scratch, not state: every step and refresh
// writes its configuration from qpos/qvel before reading it back.
struct ArmWork final : Workspace {
  explicit ArmWork(const physics::bullet::ArticulationDesc& desc) : art(desc) {}
  physics::bullet::Articulation art;
};

class InvertedPendulumEnv final : public Env {
 public:
  explicit InvertedPendulumEnv(const InvertedPendulumOptions& options)
      : options_(options), model_(inverted_pendulum_model(options.legacy_capsule_inertia)) {
    const bool v4 = options.version == Version::v4;
    spec_.name = !options.name.empty() ? options.name : (v4 ? "inverted-pendulum-v4" : "inverted-pendulum");
    spec_.obs_dim = 4;
    spec_.act_dim = 1;
    spec_.nq = kNq;
    spec_.nv = kNq;
    spec_.aux_dim = 0;
    spec_.act_low = {-kCtrlLimit};
    spec_.act_high = {kCtrlLimit};
    spec_.max_steps = options.max_steps;
    spec_.dt = 0.04;
    spec_.render_fps = 25;
    spec_.reward_terms = {"reward_survive"};
  }

  const EnvSpec& spec() const override { return spec_; }

  void step(EnvData& d, std::span<const double> actions) const override {
    flag_nonfinite_actions(spec_, d, actions);
    const bool v4 = options_.version == Version::v4;
    physics::bullet::Articulation& art = arm(d);
    for (int i = 0; i < d.n_envs; ++i) {
      d.success[i] = 0;
      if (d.invalid[i]) {
        d.reward_terms[i] = 0.0;
        continue;
      }
      double* qpos = &d.qpos[i * kNq];
      double* qvel = &d.qvel[i * kNq];
      const double ctrl[2] = {actions[i], 0.0};  // the motor drives the slider only
      if (!art.step_if_finite(std::span<double>(qpos, kNq), std::span<double>(qvel, kNq), ctrl)) {
        d.invalid[i] = 1;  // blow-up: keep the pre-step state, finish_step terminates
        d.reward_terms[i] = 0.0;
        continue;
      }
      write_obs(d, i);
      const bool terminated = std::abs(qpos[1]) > kTerminationAngle;
      d.terminated[i] = terminated ? 1 : 0;
      d.reward[i] = (v4 || !terminated) ? 1.0 : 0.0;
      d.reward_terms[i] = d.reward[i];
      // The course's success: the rollout survived the whole cap (finish_step sets truncated).
      d.success[i] = (!terminated && d.elapsed[i] + 1 >= spec_.max_steps) ? 1 : 0;
    }
    finish_step(*this, d);
  }

  void set_state(EnvData& d, int i, std::span<const double> qpos, std::span<const double> qvel,
                 std::span<const double> aux) const override {
    core::check(i >= 0 && i < d.n_envs, "inverted-pendulum set_state: env index out of range");
    core::check(qpos.size() == kNq && qvel.size() == kNq, "inverted-pendulum set_state: qpos and qvel need 2 values");
    core::check(aux.empty(), "inverted-pendulum set_state: the env has no aux state");
    for (int k = 0; k < kNq; ++k) {
      d.qpos[i * kNq + k] = qpos[k];
      d.qvel[i * kNq + k] = qvel[k];
    }
    write_obs(d, i);
    d.success[i] = 0;
  }

 protected:
  void reset_model(EnvData& d, int i, core::Rng& rng) const override {
    // Gymnasium: qpos = init_qpos + U(-s, s, nq), then qvel = init_qvel + U(-s, s, nv).
    const double s = options_.reset_noise_scale;
    for (int k = 0; k < kNq; ++k) d.qpos[i * kNq + k] = rng.uniform(-s, s);
    for (int k = 0; k < kNq; ++k) d.qvel[i * kNq + k] = rng.uniform(-s, s);
    write_obs(d, i);
    d.success[i] = 0;
  }

  std::unique_ptr<Workspace> make_workspace() const override { return std::make_unique<ArmWork>(model_); }

 private:
  physics::bullet::Articulation& arm(EnvData& d) const { return static_cast<ArmWork*>(workspace(d))->art; }

  static void write_obs(EnvData& d, int i) {
    double* obs = &d.obs[i * 4];
    obs[0] = d.qpos[i * kNq];
    obs[1] = d.qpos[i * kNq + 1];
    obs[2] = d.qvel[i * kNq];
    obs[3] = d.qvel[i * kNq + 1];
    d.distance[i] = std::abs(obs[1]);
  }

  InvertedPendulumOptions options_;
  EnvSpec spec_;
  physics::bullet::ArticulationDesc model_;
};

}  // namespace

std::unique_ptr<Env> make_inverted_pendulum(const InvertedPendulumOptions& options) {
  core::check(options.max_steps > 0, "make_inverted_pendulum: max_steps must be positive");
  return std::make_unique<InvertedPendulumEnv>(options);
}

std::unique_ptr<Env> make_inverted_pendulum(int max_steps, Version version) {
  InvertedPendulumOptions options;
  options.max_steps = max_steps;
  options.version = version;
  return make_inverted_pendulum(options);
}

}  // namespace mimic::envs::inverted_pendulum
