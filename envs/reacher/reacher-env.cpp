module;
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
module mimic.envs.reacher;
import mimic.core;
import mimic.envs.api;
import mimic.physics.bullet;

namespace mimic::envs::reacher {
namespace {

constexpr int kNq = 4;  // joint0, joint1, target_x, target_y (MuJoCo's layout)
constexpr double kDt = 0.02;
constexpr std::array<double, 3> kFingertip{kLink1Length, 0.0, 0.0};  // in link 1's frame

// The Bullet articulation one EnvData steps on. Scratch, not state: every step and refresh
// writes its configuration from qpos/qvel before reading it back.
struct ArmWork final : Workspace {
  explicit ArmWork(const physics::bullet::ArticulationDesc& desc) : art(desc) {}
  physics::bullet::Articulation art;
};

class ReacherEnv final : public Env {
 public:
  explicit ReacherEnv(const ReacherOptions& options)
      : options_(options), model_(reacher_model(options.legacy_capsule_inertia)) {
    const bool v4 = options.version == Version::v4;
    spec_.name = !options.name.empty() ? options.name : (v4 ? "reacher-v4" : "reacher");
    spec_.obs_dim = v4 ? 11 : 10;
    spec_.act_dim = 2;
    spec_.nq = kNq;
    spec_.nv = kNq;
    spec_.aux_dim = 0;
    spec_.act_low = {-1.0, -1.0};
    spec_.act_high = {1.0, 1.0};
    spec_.max_steps = options.max_steps;
    spec_.dt = kDt;
    spec_.render_fps = 50;
    spec_.reward_terms = {"reward_dist", "reward_ctrl"};
    if (v4) {  // v4 fixes both weights at 1
      options_.reward_dist_weight = 1.0;
      options_.reward_control_weight = 1.0;
    }
  }

  const EnvSpec& spec() const override { return spec_; }

  void step(EnvData& d, std::span<const double> actions) const override {
    flag_nonfinite_actions(spec_, d, actions);
    const bool v4 = options_.version == Version::v4;
    const int od = spec_.obs_dim;
    physics::bullet::Articulation& art = arm(d);
    for (int i = 0; i < d.n_envs; ++i) {
      double* terms = &d.reward_terms[i * 2];
      if (d.invalid[i]) {
        terms[0] = terms[1] = 0.0;
        continue;
      }
      const double* a = &actions[i * 2];
      double* qpos = &d.qpos[i * kNq];
      double* qvel = &d.qvel[i * kNq];
      double* obs = &d.obs[i * od];
      // v4 rewards the state the agent acted on: -|obs[8:11]| of the pre-step observation.
      const double pre_dist = std::sqrt(obs[8] * obs[8] + obs[9] * obs[9]);
      // The arm's two joints are the articulation; the target's slide joints (qpos[2:4]) are not.
      if (!art.step_if_finite(std::span<double>(qpos, 2), std::span<double>(qvel, 2), std::span<const double>(a, 2))) {
        d.invalid[i] = 1;  // blow-up: keep the pre-step state, finish_step terminates
        terms[0] = terms[1] = 0.0;
        continue;
      }
      // The target's slide joints carry no force: MuJoCo's RK4 moves them at constant speed.
      qpos[2] += kDt * qvel[2];
      qpos[3] += kDt * qvel[3];
      write_obs(d, i, art.chain().point_world(1, kFingertip));
      const double ctrl_cost = a[0] * a[0] + a[1] * a[1];
      terms[0] = -options_.reward_dist_weight * (v4 ? pre_dist : d.distance[i]);
      terms[1] = -options_.reward_control_weight * ctrl_cost;
      d.reward[i] = terms[0] + terms[1];
      d.terminated[i] = 0;
    }
    finish_step(*this, d);
  }

  void set_state(EnvData& d, int i, std::span<const double> qpos, std::span<const double> qvel,
                 std::span<const double> aux) const override {
    core::check(i >= 0 && i < d.n_envs, "reacher set_state: env index out of range");
    core::check(qpos.size() == kNq && qvel.size() == kNq, "reacher set_state: qpos and qvel need 4 values");
    core::check(aux.empty(), "reacher set_state: the env has no aux state");
    for (int k = 0; k < kNq; ++k) {
      d.qpos[i * kNq + k] = qpos[k];
      d.qvel[i * kNq + k] = qvel[k];
    }
    refresh(d, i);
  }

 protected:
  void reset_model(EnvData& d, int i, core::Rng& rng) const override {
    // Gymnasium's reset_model, draw for draw (docs/environments.md §2.4).
    double* qpos = &d.qpos[i * kNq];
    double* qvel = &d.qvel[i * kNq];
    const double init_qpos[kNq] = {0.0, 0.0, 0.1, -0.1};
    for (int k = 0; k < kNq; ++k) qpos[k] = init_qpos[k] + rng.uniform(-0.1, 0.1);
    double gx = 0.0, gy = 0.0;
    do {
      gx = rng.uniform(-0.2, 0.2);
      gy = rng.uniform(-0.2, 0.2);
    } while (std::sqrt(gx * gx + gy * gy) >= 0.2);
    qpos[2] = gx;
    qpos[3] = gy;
    for (int k = 0; k < kNq; ++k) qvel[k] = rng.uniform(-0.005, 0.005);
    qvel[2] = qvel[3] = 0.0;
    refresh(d, i);
  }

  std::unique_ptr<Workspace> make_workspace() const override { return std::make_unique<ArmWork>(model_); }

 private:
  physics::bullet::Articulation& arm(EnvData& d) const { return static_cast<ArmWork*>(workspace(d))->art; }

  // Gymnasium's set_state calls mj_forward: fresh kinematics of the current qpos.
  void refresh(EnvData& d, int i) const {
    physics::bullet::Chain& chain = arm(d).chain();
    chain.set_positions(std::span<const double>(&d.qpos[i * kNq], 2));
    write_obs(d, i, chain.point_world(1, kFingertip));
  }

  void write_obs(EnvData& d, int i, const std::array<double, 3>& tip) const {
    const double* qpos = &d.qpos[i * kNq];
    const double* qvel = &d.qvel[i * kNq];
    double* obs = &d.obs[i * spec_.obs_dim];
    obs[0] = std::cos(qpos[0]);
    obs[1] = std::cos(qpos[1]);
    obs[2] = std::sin(qpos[0]);
    obs[3] = std::sin(qpos[1]);
    obs[4] = qpos[2];
    obs[5] = qpos[3];
    obs[6] = qvel[0];
    obs[7] = qvel[1];
    obs[8] = tip[0] - qpos[2];
    obs[9] = tip[1] - qpos[3];
    if (spec_.obs_dim == 11) obs[10] = 0.0;  // fingertip and target share z = 0.01
    d.distance[i] = std::sqrt(obs[8] * obs[8] + obs[9] * obs[9]);
    d.success[i] = d.distance[i] < kSuccessDistance ? 1 : 0;
  }

  ReacherOptions options_;
  EnvSpec spec_;
  physics::bullet::ArticulationDesc model_;
};

}  // namespace

std::unique_ptr<Env> make_reacher(const ReacherOptions& options) {
  core::check(options.max_steps > 0, "make_reacher: max_steps must be positive");
  return std::make_unique<ReacherEnv>(options);
}

}  // namespace mimic::envs::reacher
