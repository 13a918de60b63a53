module;
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>
export module mimic.envs.point_maze:env;
import :maze;
import mimic.core;
import mimic.envs.api;

namespace mimic::envs::point_maze {
class WorldMaker;  // builds each EnvData's Box2D worlds, its workspace (point_maze-scratch.cppm)
}

export namespace mimic::envs::point_maze {

/// Ball, actuator and maze constants (docs/environments.md §4.1, §4.2, §4.7).
inline constexpr double kDt = 0.01;                          // s per env step (timestep 0.01, frame_skip 1)
inline constexpr double kBallRadius = 0.1;                   // m
inline constexpr double kBallDensity = 133.33333333333334;   // kg/m^2: m = ρπr² = 4.1887902 kg, MuJoCo's sphere mass
inline constexpr double kBallDamping = 0.23873241463784298;  // 1/s: b/m with b = 1 N·s/m
inline constexpr double kGear = 100.0;                       // N per unit action
inline constexpr double kVelocityLimit = 5.0;                // m/s, per axis, clipped before each step
inline constexpr double kGoalRadius = 0.45;                  // success: distance <= 0.45
inline constexpr double kPositionNoise = 0.25;               // ± cell fractions added to goal and start
inline constexpr double kWallInset = 0.0035;                 // wall skin correction δ (see docs/environments.md §4.7)

/// Gymnasium-Robotics' reward_type.
enum class RewardType { sparse, dense };

/// Options of the Gymnasium-Robotics PointMaze_*-v3 envs (defaults are Gymnasium-Robotics').
struct PointMazeOptions {
  MazeId maze = MazeId::umaze;
  std::vector<std::string> map;  // non-empty: a custom map (MazeMap::parse rows) instead of `maze`
  RewardType reward_type = RewardType::sparse;
  bool continuing_task = true;     // false: terminated when the goal is reached
  bool reset_target = false;       // with continuing_task: draw a new goal once this one is reached
  int max_steps = 0;               // 0: default_max_steps(maze) (300 / 300 / 600 / 800); no cap for a custom map
  std::optional<Cell> goal_cell;   // reset option "goal_cell" applied at every reset (noise still added)
  std::optional<Cell> reset_cell;  // reset option "reset_cell" applied at every reset (noise still added)
  bool walls = true;               // false: the bare point.xml plane (the golden free-space runs)
};

/// Options of the course's fixed-goal MEDIUM env (CSE 579 reach_goal/envs/pointmaze_env.py).
struct CourseOptions {
  int max_steps = 300;  // the course rollout loop's limit
  bool walls = true;
};

/// Fixed goal of the course env: the corner shared by cells (1,1), (1,2), (2,1), (2,2).
inline constexpr Xy kCourseGoal{-2.0, 2.0};
/// Centre of the course env's start distribution (± kPositionNoise per axis).
inline constexpr Xy kCourseStart{-0.5, -2.0};

/// PointMaze on a Box2D world (docs/environments.md §4). Observation of the v3 envs (Gymnasium's dict,
/// flattened): [x, y, vx, vy, achieved_x, achieved_y, desired_x, desired_y] (8); of the course
/// env: [x, y, vx, vy] (4). qpos = ball (x, y), qvel = (vx, vy), aux = goal (x, y).
/// reward_terms = {sparse (1 if d <= 0.45), dense (exp(−d))}; the reward is one of them.
/// Box2D holds float32: qpos/qvel written by reset, set_state and step are float32 values.
class PointMazeEnv final : public Env {
 public:
  /// A PointMaze_*-v3 env.
  explicit PointMazeEnv(const PointMazeOptions& options);
  /// The course's fixed-goal MEDIUM env.
  explicit PointMazeEnv(const CourseOptions& options);
  ~PointMazeEnv() override;

  /// Spaces and sizes.
  [[nodiscard]] const EnvSpec& spec() const override { return spec_; }
  /// One PointEnv.step per env: clip a to [−1, 1], clip v per axis to [−5, 5], force 100·a, one
  /// Box2D step; then reward, termination, success and (continuing + reset_target) a new goal.
  void step(EnvData& data, std::span<const double> actions) const override;
  /// Sets ball position and velocity (rounded to float32) and, if given, the goal.
  void set_state(EnvData& data, int i, std::span<const double> qpos, std::span<const double> qvel,
                 std::span<const double> aux = {}) const override;

  /// The maze map.
  [[nodiscard]] const MazeMap& maze() const { return maze_; }
  /// True for the course env (4-D observation, fixed goal, terminates on success).
  [[nodiscard]] bool is_course() const { return course_; }
  /// The v3 options this env was built with (defaults for the course env).
  [[nodiscard]] const PointMazeOptions& options() const { return options_; }
  /// Goal of env `i`.
  [[nodiscard]] Xy goal(const EnvData& data, int i) const;

 protected:
  void reset_model(EnvData& data, int i, core::Rng& rng) const override;
  /// The Box2D worlds of one EnvData (one per env, built on its first step).
  [[nodiscard]] std::unique_ptr<Workspace> make_workspace() const override;

 private:
  void init_common(bool walls);
  void write_obs(EnvData& data, int i) const;
  Xy draw_goal(core::Rng& rng, bool use_goal_cell) const;

  PointMazeOptions options_;
  bool course_ = false;
  MazeMap maze_;
  EnvSpec spec_;
  std::vector<std::vector<Xy>> loops_;  // wall boundary loops handed to each Box2D world
  std::unique_ptr<WorldMaker> worlds_;  // immutable: the worlds themselves live in EnvData
};

/// Builds a PointMaze_*-v3 env.
std::unique_ptr<Env> make_point_maze(const PointMazeOptions& options = {});
/// Builds the course's fixed-goal MEDIUM env.
std::unique_ptr<Env> make_point_maze_course(const CourseOptions& options = {});

/// Registry names this module provides: pointmaze-{umaze,open,medium,large,course}, the
/// -dense reward variants and the diverse maps (pointmaze-medium-diverse-g, ...).
std::vector<std::string> point_maze_env_names();
/// Builds the env called `name` (see point_maze_env_names); unknown names are an error listing the valid ones.
core::Expected<std::unique_ptr<Env>> make_point_maze_env(std::string_view name);

}  // namespace mimic::envs::point_maze
