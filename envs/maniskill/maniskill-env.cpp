module;
#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <string>
module mimic.envs.maniskill;
import :scratch;
import mimic.core;
import mimic.envs.api;
import mimic.physics.bullet;

namespace mimic::envs::maniskill {
namespace {

namespace bt = physics::bullet;

bt::Pose cube_pose(const double* q) {
  return {{q[kQCube], q[kQCube + 1], q[kQCube + 2]},
          {q[kQCubeQuat], q[kQCubeQuat + 1], q[kQCubeQuat + 2], q[kQCubeQuat + 3]}};
}

bt::Pose tcp_world(const double* q) {
  bt::Pose tcp = bt::panda_tcp_pose(std::span<const double>(q, bt::kPandaArmDofs));
  for (int k = 0; k < 3; ++k) tcp.p[k] += bt::kPandaBaseWorld[k];
  return tcp;
}

bool all_finite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

class ManiSkillEnv final : public Env {
 public:
  explicit ManiSkillEnv(const ManiSkillOptions& options) : opt_(options), pool_(world_def(options)) {
    spec_.name = !options.name.empty() ? options.name : std::string(task_name(options.task));
    spec_.obs_dim = obs_dim(options.task);
    spec_.act_dim = act_dim(options.control_mode);
    spec_.nq = kNq;
    spec_.nv = kNv;
    spec_.aux_dim = kAuxDim;
    spec_.act_low.assign(spec_.act_dim, 0.0);
    spec_.act_high.assign(spec_.act_dim, 0.0);
    action_bounds(options.control_mode, spec_.act_low, spec_.act_high);
    spec_.max_steps = options.max_steps;
    spec_.dt = kPhysicsSteps * 0.01;
    spec_.render_fps = 20;  // the control frequency (replay_trajectory's video default)
  }

  const EnvSpec& spec() const override { return spec_; }

  void step(EnvData& d, std::span<const double> actions) const override {
    flag_nonfinite_actions(spec_, d, actions);
    Scratch* s = pool_.acquire();
    for (int i = 0; i < d.n_envs; ++i) {
      if (d.invalid[i]) continue;
      if (!step_one(*s, d, i, &actions[static_cast<std::size_t>(i) * spec_.act_dim])) d.invalid[i] = 1;
    }
    pool_.release(s);
    finish_step(*this, d);
  }

  void set_state(EnvData& d, int i, std::span<const double> qpos, std::span<const double> qvel,
                 std::span<const double> aux) const override {
    core::check(i >= 0 && i < d.n_envs, "maniskill set_state: env index out of range");
    core::check(qpos.size() == kNq && qvel.size() == kNv, "maniskill set_state: qpos needs 16 and qvel 15 values");
    core::check(aux.empty() || aux.size() == kAuxDim, "maniskill set_state: aux needs 13 values or none");
    std::copy(qpos.begin(), qpos.end(), &d.qpos[static_cast<std::size_t>(i) * kNq]);
    std::copy(qvel.begin(), qvel.end(), &d.qvel[static_cast<std::size_t>(i) * kNv]);
    if (!aux.empty()) std::copy(aux.begin(), aux.end(), &d.aux[static_cast<std::size_t>(i) * kAuxDim]);
    refresh(d, i);
  }

 protected:
  void reset_model(EnvData& d, int i, core::Rng& rng) const override {
    const InitialState init = sample_initial_state(opt_.task, rng);
    double* q = &d.qpos[static_cast<std::size_t>(i) * kNq];
    double* v = &d.qvel[static_cast<std::size_t>(i) * kNv];
    double* aux = &d.aux[static_cast<std::size_t>(i) * kAuxDim];
    std::copy(init.qpos, init.qpos + 9, q);
    std::copy(init.cube.p.begin(), init.cube.p.end(), q + kQCube);
    std::copy(init.cube.q.begin(), init.cube.q.end(), q + kQCubeQuat);
    std::fill(v, v + kNv, 0.0);
    std::copy(init.goal.begin(), init.goal.end(), aux + kAuxGoal);
    aux[kAuxGrasped] = 0.0;
    std::copy(init.qpos, init.qpos + 9, aux + kAuxTargets);  // controllers reset to the current qpos
    refresh(d, i);
  }

 private:
  static bt::TabletopDef world_def(const ManiSkillOptions& o) {
    bt::TabletopDef def;
    def.solver_iterations = o.solver_iterations;
    return def;
  }

  bool step_one(Scratch& s, EnvData& d, int i, const double* action) const;
  void evaluate_into(EnvData& d, int i) const;
  void refresh(EnvData& d, int i) const { evaluate_into(d, i); }

  ManiSkillOptions opt_;
  EnvSpec spec_;
  mutable ScratchPool pool_;
};

bool ManiSkillEnv::step_one(Scratch& s, EnvData& d, int i, const double* action) const {
  double* q = &d.qpos[static_cast<std::size_t>(i) * kNq];
  double* v = &d.qvel[static_cast<std::size_t>(i) * kNv];
  double* aux = &d.aux[static_cast<std::size_t>(i) * kAuxDim];
  s.world.set_robot(std::span<const double>(q, 9), std::span<const double>(v, 9));
  s.world.set_cube(s.cube, bt::BodyState{cube_pose(q),
                                         {v[kVCube], v[kVCube + 1], v[kVCube + 2]},
                                         {v[kVCubeAng], v[kVCubeAng + 1], v[kVCubeAng + 2]}});
  double targets[9];
  drive_targets(opt_.control_mode, opt_.ik, std::span<const double>(action, spec_.act_dim),
                std::span<const double>(q, 9), targets);
  s.world.set_drive_targets(targets);
  for (int k = 0; k < kPhysicsSteps; ++k) s.world.step();
  double qn[kNq], vn[kNv];
  s.world.robot(std::span<double>(qn, 9), std::span<double>(vn, 9));
  const bt::BodyState cube = s.world.cube(s.cube);
  std::copy(cube.pose.p.begin(), cube.pose.p.end(), qn + kQCube);
  // PhysX integrates the quaternion, so its sign is continuous; keep the representative nearest
  // the previous one (Bullet rebuilds it from a rotation matrix).
  const double* prev = q + kQCubeQuat;
  const double dot =
      prev[0] * cube.pose.q[0] + prev[1] * cube.pose.q[1] + prev[2] * cube.pose.q[2] + prev[3] * cube.pose.q[3];
  for (int k = 0; k < 4; ++k) qn[kQCubeQuat + k] = dot < 0.0 ? -cube.pose.q[k] : cube.pose.q[k];
  std::copy(cube.linear_velocity.begin(), cube.linear_velocity.end(), vn + kVCube);
  std::copy(cube.angular_velocity.begin(), cube.angular_velocity.end(), vn + kVCubeAng);
  if (!all_finite(qn) || !all_finite(vn)) return false;  // blow-up: keep the pre-step state
  std::copy(qn, qn + kNq, q);
  std::copy(vn, vn + kNv, v);
  std::copy(targets, targets + 9, aux + kAuxTargets);
  const bt::Pose tcp = tcp_world(q);
  aux[kAuxGrasped] = is_grasping(s.world.finger_forces(s.cube), bt::quat_rotate(tcp.q, {0.0, 1.0, 0.0})) ? 1.0 : 0.0;
  evaluate_into(d, i);
  return true;
}

void ManiSkillEnv::evaluate_into(EnvData& d, int i) const {
  const double* q = &d.qpos[static_cast<std::size_t>(i) * kNq];
  const double* v = &d.qvel[static_cast<std::size_t>(i) * kNv];
  const double* aux = &d.aux[static_cast<std::size_t>(i) * kAuxDim];
  TaskState ts;
  ts.qpos = std::span<const double>(q, 9);
  ts.qvel = std::span<const double>(v, 9);
  ts.tcp = tcp_world(q);
  ts.cube = cube_pose(q);
  ts.goal = {aux[kAuxGoal], aux[kAuxGoal + 1], aux[kAuxGoal + 2]};
  ts.grasped = aux[kAuxGrasped] != 0.0;
  const Evaluation e = evaluate(opt_.task, ts);
  write_obs(opt_.task, ts, std::span<double>(&d.obs[static_cast<std::size_t>(i) * spec_.obs_dim], spec_.obs_dim));
  d.success[i] = e.success ? 1 : 0;
  d.distance[i] = e.distance;
  d.reward[i] = reward(opt_.task, opt_.reward_mode, ts, e);
  d.terminated[i] = e.success ? 1 : 0;  // ManiSkill: terminated = success (no failure condition)
}

}  // namespace

std::unique_ptr<Env> make_maniskill_env(const ManiSkillOptions& options) {
  core::check(options.max_steps > 0, "make_maniskill_env: max_steps must be positive");
  core::check(options.solver_iterations > 0, "make_maniskill_env: solver_iterations must be positive");
  return std::make_unique<ManiSkillEnv>(options);
}

}  // namespace mimic::envs::maniskill
