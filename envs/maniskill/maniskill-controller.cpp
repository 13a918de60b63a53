module;
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
module mimic.envs.maniskill;
import mimic.physics.bullet;

namespace mimic::envs::maniskill {
namespace {

namespace bt = physics::bullet;

constexpr double kPosStep = 0.1;   // pos_lower/upper and the joint deltas: +-0.1 per unit action
constexpr double kRotStep = -0.1;  // pd_ee_delta_pose multiplies the rotation by rot_lower (-0.1)

double clip1(double a) { return std::clamp(a, -1.0, 1.0); }

// The TCP target of the EE modes in the root frame (= base frame): the measured pose moved by
// the scaled action (pd_ee_pose.py compute_target_pose, root_translation[:root_aligned_body_rotation]).
bt::Pose ee_target(ControlMode mode, std::span<const double> a, const bt::Pose& now) {
  bt::Pose target = now;
  for (int k = 0; k < 3; ++k) target.p[k] += kPosStep * clip1(a[k]);
  if (mode == ControlMode::pd_ee_delta_pose) {
    bt::Vec3 rot{a[3], a[4], a[5]};
    const double norm = std::sqrt(rot[0] * rot[0] + rot[1] * rot[1] + rot[2] * rot[2]);
    for (double& r : rot) r = (norm > 1.0 ? r / norm : r) * kRotStep;  // clipped by norm, not per axis
    target.q = bt::quat_multiply(bt::quat_from_euler_xyz(rot), now.q);
    if (target.q[0] < 0.0)  // torch's quaternion_multiply returns the w >= 0 representative
      for (double& c : target.q) c = -c;
  }
  return target;
}

// The GPU path's delta: [dp; rotation as XYZ Euler angles], both already scaled.
std::array<double, 6> lm_delta(ControlMode mode, std::span<const double> a) {
  std::array<double, 6> d{};
  for (int k = 0; k < 3; ++k) d[k] = kPosStep * clip1(a[k]);
  if (mode == ControlMode::pd_ee_delta_pose) {
    const double norm = std::sqrt(a[3] * a[3] + a[4] * a[4] + a[5] * a[5]);
    for (int k = 0; k < 3; ++k) d[3 + k] = (norm > 1.0 ? a[3 + k] / norm : a[3 + k]) * kRotStep;
  }
  return d;
}

bool arm_targets(ControlMode mode, IkSolver ik, std::span<const double> a, std::span<const double> q,
                 std::span<double> t) {
  constexpr int n = bt::kPandaArmDofs;
  switch (mode) {
    case ControlMode::pd_joint_delta_pos:
      for (int k = 0; k < n; ++k) t[k] = q[k] + kPosStep * clip1(a[k]);
      return true;
    case ControlMode::pd_joint_pos:
      for (int k = 0; k < n; ++k) t[k] = a[k];  // ManiSkill passes absolute targets on unclipped
      return true;
    default:
      break;
  }
  if (ik == IkSolver::lm) {
    const std::array<double, 6> d = lm_delta(mode, a);
    const auto sol = bt::panda_ik_lm_step(q.first(n), d);
    std::copy(sol.begin(), sol.end(), t.begin());
    return true;
  }
  const bt::Pose now = bt::panda_tcp_pose(q.first(n));
  const bt::IkResult sol = bt::panda_ik_clik(ee_target(mode, a, now), q.first(n));
  for (int k = 0; k < n; ++k) t[k] = sol.success ? sol.q[k] : q[k];  // failure: hold the arm
  return sol.success;
}

}  // namespace

void action_bounds(ControlMode mode, std::span<double> low, std::span<double> high) {
  const int n = act_dim(mode);
  for (int k = 0; k < n; ++k) {
    low[k] = -1.0;
    high[k] = 1.0;
  }
  if (mode == ControlMode::pd_joint_pos)
    for (int k = 0; k < bt::kPandaArmDofs; ++k) {
      low[k] = bt::kPandaLower[k];
      high[k] = bt::kPandaUpper[k];
    }
}

double gripper_target(double a) { return 0.015 + 0.025 * clip1(a); }

bool drive_targets(ControlMode mode, IkSolver ik, std::span<const double> action, std::span<const double> qpos,
                   std::span<double> targets) {
  const bool ok = arm_targets(mode, ik, action, qpos, targets);
  targets[7] = targets[8] = gripper_target(action[act_dim(mode) - 1]);
  return ok;
}

}  // namespace mimic::envs::maniskill
