module;
#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
module mimic.envs.maniskill;
import mimic.core;
import mimic.physics.bullet;

namespace mimic::envs::maniskill {
namespace {

namespace bt = physics::bullet;

double norm3(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); }

// common.compute_angle_between: the angle of two vectors, 90 degrees when either is ~0.
double angle_between(const bt::Vec3& a, const bt::Vec3& b) {
  const double na = norm3(a[0], a[1], a[2]), nb = norm3(b[0], b[1], b[2]);
  if (na < 1e-6 || nb < 1e-6) return 0.5 * std::numbers::pi;
  const double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

double push_dense(const TaskState& s, const Evaluation& e) {
  // tcp_push_pose: 2.5 cm behind the cube centre along -x (cube_half_size + 0.005).
  const double d =
      norm3(s.cube.p[0] - kCubeHalf - 0.005 - s.tcp.p[0], s.cube.p[1] - s.tcp.p[1], s.cube.p[2] - s.tcp.p[2]);
  double r = 1.0 - std::tanh(5.0 * d);
  const double reached = d < 0.01 ? 1.0 : 0.0;
  const double place = 1.0 - std::tanh(5.0 * e.distance);
  const double z = 1.0 - std::tanh(5.0 * std::abs(s.cube.p[2] - kCubeHalf));
  r += place * reached + place * z * reached;
  return e.success ? 4.0 : r;
}

double pick_dense(const TaskState& s, const Evaluation& e) {
  const double reach = norm3(s.cube.p[0] - s.tcp.p[0], s.cube.p[1] - s.tcp.p[1], s.cube.p[2] - s.tcp.p[2]);
  const double g = s.grasped ? 1.0 : 0.0;
  double r = 1.0 - std::tanh(5.0 * reach) + g + g * (1.0 - std::tanh(5.0 * e.distance));
  double arm = 0.0;  // the static bonus uses the L2 norm of the arm velocities (success uses max-abs)
  for (int k = 0; k < 7; ++k) arm += s.qvel[k] * s.qvel[k];
  r += (e.placed ? 1.0 : 0.0) * (1.0 - std::tanh(5.0 * std::sqrt(arm)));
  return e.success ? 5.0 : r;
}

void put_pose(const bt::Pose& p, double* out) {
  for (int k = 0; k < 3; ++k) out[k] = p.p[k];
  for (int k = 0; k < 4; ++k) out[3 + k] = p.q[k];
}

}  // namespace

Evaluation evaluate(Task task, const TaskState& s) {
  Evaluation e;
  if (task == Task::push_cube) {
    e.distance = std::hypot(s.cube.p[0] - s.goal[0], s.cube.p[1] - s.goal[1]);
    e.placed = e.distance < 0.1 && s.cube.p[2] < kCubeHalf + 5e-3;  // goal_radius 0.1
    e.success = e.placed;
    return e;
  }
  e.distance = norm3(s.goal[0] - s.cube.p[0], s.goal[1] - s.cube.p[1], s.goal[2] - s.cube.p[2]);
  e.placed = e.distance <= 0.025;  // goal_thresh
  double fastest = 0.0;
  for (int k = 0; k < 7; ++k) fastest = std::max(fastest, std::abs(s.qvel[k]));
  e.robot_static = fastest <= 0.2;
  e.success = e.placed && e.robot_static;
  return e;
}

double dense_reward(Task task, const TaskState& s, const Evaluation& e) {
  return task == Task::push_cube ? push_dense(s, e) : pick_dense(s, e);
}

double reward(Task task, RewardMode mode, const TaskState& s, const Evaluation& e) {
  switch (mode) {
    case RewardMode::sparse:
      return e.success ? 1.0 : 0.0;
    case RewardMode::dense:
      return dense_reward(task, s, e);
    case RewardMode::normalized_dense:
      return dense_reward(task, s, e) / (task == Task::push_cube ? 4.0 : 5.0);
  }
  return 0.0;
}

void write_obs(Task task, const TaskState& s, std::span<double> obs) {
  double* o = obs.data();
  std::copy(s.qpos.begin(), s.qpos.end(), o);
  std::copy(s.qvel.begin(), s.qvel.end(), o + 9);
  if (task == Task::push_cube) {  // tcp_pose, goal_pos, obj_pose
    put_pose(s.tcp, o + 18);
    for (int k = 0; k < 3; ++k) o[25 + k] = s.goal[k];
    put_pose(s.cube, o + 28);
    return;
  }
  // is_grasped, tcp_pose, goal_pos, obj_pose, tcp_to_obj_pos, obj_to_goal_pos
  o[18] = s.grasped ? 1.0 : 0.0;
  put_pose(s.tcp, o + 19);
  for (int k = 0; k < 3; ++k) o[26 + k] = s.goal[k];
  put_pose(s.cube, o + 29);
  for (int k = 0; k < 3; ++k) {
    o[36 + k] = s.cube.p[k] - s.tcp.p[k];
    o[39 + k] = s.goal[k] - s.cube.p[k];
  }
}

bool is_grasping(const bt::FingerForces& f, const bt::Vec3& hand_y) {
  constexpr double kMinForce = 0.5, kMaxAngle = 85.0 * std::numbers::pi / 180.0;
  const bt::Vec3 open_right{-hand_y[0], -hand_y[1], -hand_y[2]};
  const bool left = norm3(f.left[0], f.left[1], f.left[2]) >= kMinForce && angle_between(hand_y, f.left) <= kMaxAngle;
  const bool right =
      norm3(f.right[0], f.right[1], f.right[2]) >= kMinForce && angle_between(open_right, f.right) <= kMaxAngle;
  return left && right;
}

InitialState sample_initial_state(Task task, core::Rng& rng) {
  InitialState s{};
  for (int k = 0; k < 9; ++k) s.qpos[k] = bt::kPandaRest[k] + 0.02 * rng.normal();
  s.qpos[7] = s.qpos[8] = 0.04;  // TableSceneBuilder overwrites the fingers
  const double x = rng.uniform(-0.1, 0.1), y = rng.uniform(-0.1, 0.1);
  s.cube.p = {x, y, kCubeHalf};
  if (task == Task::push_cube) {
    s.goal = {x + 0.2, y, 1e-3};  // 0.1 + goal_radius ahead in x, just above the table
    return s;
  }
  // random_quaternions(lock_x, lock_y): yaw ~ U(0, 2 pi), standardised to w >= 0.
  const double yaw = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const double sign = std::cos(0.5 * yaw) < 0.0 ? -1.0 : 1.0;
  s.cube.q = {sign * std::cos(0.5 * yaw), 0.0, 0.0, sign * std::sin(0.5 * yaw)};
  const double gx = rng.uniform(-0.1, 0.1), gy = rng.uniform(-0.1, 0.1);
  s.goal = {gx, gy, kCubeHalf + rng.uniform(0.0, 0.3)};
  return s;
}

}  // namespace mimic::envs::maniskill
