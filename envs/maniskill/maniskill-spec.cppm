module;
#include <optional>
#include <string>
#include <string_view>
#include <vector>
export module mimic.envs.maniskill:spec;

export namespace mimic::envs::maniskill {

/// The two ManiSkill 3 tabletop tasks (docs/manipulation.md Part A §1, Part B §1).
enum class Task { push_cube, pick_cube };

/// ManiSkill's Panda controllers that the port implements (docs/manipulation.md Part A §5, Part B §7, pd_ee_pose.py).
enum class ControlMode {
  pd_joint_delta_pos,  ///< ManiSkill's default: target = measured qpos + 0.1 clip(a)
  pd_joint_pos,        ///< absolute arm targets, not clipped
  pd_ee_delta_pos,     ///< TCP position delta 0.1 clip(a) in the root frame, orientation held, IK
  pd_ee_delta_pose,    ///< position delta plus rotation -0.1 a (norm-clipped) as XYZ Euler, root-aligned, IK
};

/// ManiSkill's reward modes; normalized_dense is the default (the first supported one).
enum class RewardMode { normalized_dense, dense, sparse };

/// How the EE controllers solve IK: ManiSkill's CPU CLIK (the demos' backend, default) or its GPU
/// single Levenberg-Marquardt step.
enum class IkSolver { clik, lm };

/// Options of a ManiSkill env.
struct ManiSkillOptions {
  Task task = Task::push_cube;
  ControlMode control_mode = ControlMode::pd_joint_delta_pos;
  RewardMode reward_mode = RewardMode::normalized_dense;
  int max_steps = 50;  // max_episode_steps (ManiSkill's registration: 50)
  IkSolver ik = IkSolver::clik;
  int solver_iterations = 30;  // Bullet's PGS sweeps per physics step
  std::string name;            // spec name; empty = "pushcube" / "pickcube"
};

/// "pushcube", "PushCube-v1" (any letter case) -> the task.
std::optional<Task> parse_task(std::string_view name);
/// "pd_ee_delta_pos", ... -> the mode.
std::optional<ControlMode> parse_control_mode(std::string_view name);
/// "normalized_dense", "dense", "sparse" -> the mode.
std::optional<RewardMode> parse_reward_mode(std::string_view name);
/// "clik", "lm" -> the solver.
std::optional<IkSolver> parse_ik_solver(std::string_view name);

/// ManiSkill's id of a task ("PushCube-v1").
std::string_view task_id(Task task);
/// mimic's short name of a task ("pushcube").
std::string_view task_name(Task task);
/// The mode's ManiSkill name.
std::string_view control_mode_name(ControlMode mode);
/// The mode's ManiSkill name.
std::string_view reward_mode_name(RewardMode mode);
/// Every control mode's name, in the enum's order.
std::vector<std::string> control_mode_names();

/// Flat state-observation size: 35 (PushCube) or 42 (PickCube) for every implemented mode
/// (none of them has controller state).
int obs_dim(Task task);
/// Action size: 4 (pd_ee_delta_pos), 7 (pd_ee_delta_pose), 8 (joint modes).
int act_dim(ControlMode mode);

/// EnvData layout. qpos (16): robot qpos (9, ManiSkill's order), cube position (3), cube
/// quaternion (4, w x y z). qvel (15): robot qvel (9), cube linear (3) and angular (3) velocity.
/// aux (13): goal position (3), is_grasped after the last step (1), the drive targets the last
/// action commanded (9).
inline constexpr int kNq = 16;
inline constexpr int kNv = 15;
inline constexpr int kAuxDim = 13;
inline constexpr int kQCube = 9;       // qpos index of the cube position
inline constexpr int kQCubeQuat = 12;  // qpos index of the cube quaternion
inline constexpr int kVCube = 9;       // qvel index of the cube linear velocity
inline constexpr int kVCubeAng = 12;   // qvel index of the cube angular velocity
inline constexpr int kAuxGoal = 0;     // aux index of the goal
inline constexpr int kAuxGrasped = 3;  // aux index of is_grasped
inline constexpr int kAuxTargets = 4;  // aux index of the drive targets
inline constexpr double kCubeHalf = 0.02;
inline constexpr int kPhysicsSteps = 5;  // 100 Hz physics per 20 Hz control step

}  // namespace mimic::envs::maniskill
