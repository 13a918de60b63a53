module;
#include <span>
export module mimic.envs.maniskill:task;
import :spec;
import mimic.core;
import mimic.physics.bullet;

export namespace mimic::envs::maniskill {

/// What a task's evaluation, reward and observation read, all in world coordinates.
struct TaskState {
  std::span<const double> qpos;  // (9) robot joint positions
  std::span<const double> qvel;  // (9) robot joint velocities
  physics::bullet::Pose tcp;     // panda_hand_tcp
  physics::bullet::Pose cube;
  physics::bullet::Vec3 goal{};
  bool grasped = false;  // Panda.is_grasping(cube) after the step
};

/// A task's evaluate() (ManiSkill's info dict).
struct Evaluation {
  bool success = false;
  bool placed = false;        // PushCube: the success condition; PickCube: |goal - cube| <= 0.025
  bool robot_static = false;  // PickCube: max |arm qvel| <= 0.2
  double distance = 0.0;      // PushCube: |cube.xy - goal.xy|; PickCube: |goal - cube|
};

/// push_cube.py / pick_cube.py evaluate().
Evaluation evaluate(Task task, const TaskState& s);
/// compute_dense_reward (PushCube: max 4; PickCube: max 5, both the value on success).
double dense_reward(Task task, const TaskState& s, const Evaluation& e);
/// The step reward in `mode`: dense, dense / max (normalized_dense) or float(success) (sparse).
double reward(Task task, RewardMode mode, const TaskState& s, const Evaluation& e);
/// The flat state observation in ManiSkill's order, obs_dim(task) entries
/// (docs/manipulation.md Part A §6, Part B §4.1).
void write_obs(Task task, const TaskState& s, std::span<double> obs);
/// Panda.is_grasping(min_force 0.5 N, max_angle 85 deg): both fingers feel the cube push them
/// open. `forces` are the cube's contact forces on the fingers; `hand_y` the hand's y axis (world).
bool is_grasping(const physics::bullet::FingerForces& forces, const physics::bullet::Vec3& hand_y);

/// An initial state drawn as ManiSkill's _initialize_episode does, with mimic's RNG.
struct InitialState {
  double qpos[9];                // rest keyframe + N(0, 0.02^2), fingers 0.04
  physics::bullet::Pose cube;    // z = 0.02, xy ~ U(-0.1, 0.1)^2; PickCube: yaw ~ U(0, 2 pi), w >= 0
  physics::bullet::Vec3 goal{};  // PushCube: cube + (0.2, 0), z 0.001; PickCube: xy U(-0.1, 0.1)^2, z 0.02 + U(0, 0.3)
};
/// Draws an initial state (robot, then cube, then goal, ManiSkill's order).
InitialState sample_initial_state(Task task, core::Rng& rng);

}  // namespace mimic::envs::maniskill
