module;
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>
export module mimic.envs.point_maze:experts;
import :maze;
import :planner;
import mimic.core;
import mimic.envs.api;

export namespace mimic::envs::point_maze {

/// Gains and noise shared by the PointMaze waypoint experts (docs/environments.md §5.2, §5.4).
struct WaypointOptions {
  double p_gain = 10.0;
  double d_gain = -1.0;           // a = p·(target − pos) + d·vel
  double threshold = 0.1;         // a waypoint is reached within this distance (m)
  double waypoint_noise = 0.2;    // later waypoints are the cell centre − U(0,1)·noise per axis
  std::optional<double> fixed_u;  // replaces every U(0,1) waypoint draw (the golden run uses 0.5)
  // Documented extension for dataset diversity: N(0, σ²) added to each action component after the
  // controller's clip, then clipped to [−1, 1] again (the Minari script's noise, σ = 0.5 there).
  double action_noise = 0.0;
};

/// The Gymnasium-Robotics / Minari WaypointController (minari-dataset-generation-scripts
/// controller.py with the QIteration solver). Plans on the first act() of an episode and again
/// whenever desired_goal moves by more than 1e-3; the first target is the next cell's centre,
/// later ones centre − U(0,1)·0.2, the goal cell's target is desired_goal itself.
/// The action is clip(10·(target − pos) − vel, −1, 1). Randomness: env i uses Rng(seed).split(i).
class WaypointExpert final : public Expert {
 public:
  /// For v3 observations [x, y, vx, vy, ax, ay, gx, gy]; with `fixed_goal`, for 4-D
  /// observations [x, y, vx, vy] and that goal (e.g. the course env).
  explicit WaypointExpert(const MazeMap& maze, const WaypointOptions& options = {},
                          std::optional<Xy> fixed_goal = std::nullopt);
  /// Allocates per-env state (the only allocation).
  void prepare(int n_envs, std::uint64_t seed) override;
  /// Forgets env i's plan: the next act() plans from its observation.
  void begin_episode(int i, std::span<const double> obs) override;
  /// The controller's action for env i at `obs`.
  void act(int i, std::span<const double> obs, std::span<double> action) override;
  /// Env i's current control target (after the last act()).
  [[nodiscard]] Xy target(int i) const;
  /// Env i's current target cell.
  [[nodiscard]] Cell target_cell(int i) const;

 private:
  struct State {
    bool planned = false;
    Xy goal;               // desired_goal the plan was made for
    int goal_cell = -1;    // cell index
    int target_cell = -1;  // cell index
    Xy target;
    std::vector<int> next;  // (rows x cols) successor cell on the planned path, −1 elsewhere
    core::RngState rng;
  };
  void plan(State& s, Xy pos, Xy goal);

  MazeMap maze_;
  WaypointOptions options_;
  std::optional<Xy> fixed_goal_;
  QIterationPlanner planner_;
  std::vector<State> state_;  // (n_envs)
};

/// The two ways around the central wall of the course's MEDIUM maze.
enum class CourseRoute {
  unknown,  // neither corridor entered (yet)
  left,     // down to row 6, west to (6,1), up the left corridor
  right,    // east to (5,4), up through (4,4) to row 3
};

/// Lower-case name of a route ("left", "right", "unknown").
std::string_view course_route_name(CourseRoute route);

/// How the course controller picks its route.
enum class CourseMode {
  course,     // the course's EXPERT_PATH table: always the left route
  two_route,  // left or right with probability right_probability, independent of the start;
              // both routes enter the goal cell through its centre (no wall contact on the way)
};

/// Options of the course controller.
struct CourseExpertOptions {
  CourseMode mode = CourseMode::course;
  // The course never resets its WaypointController: once the target is the goal cell every later
  // label points straight at the goal, through walls. true reproduces that; false (default)
  // resets it at every begin_episode (documented deviation).
  bool carry_over = false;
  double right_probability = 0.5;  // two_route: chance of the right route per episode
  WaypointOptions waypoint;        // gains, thresholds, waypoint and action noise
};

/// The course's WaypointController (CSE 579 reach_goal/envs/pointmaze_expert.py) for the
/// pointmaze-course env: 4-D observations, fixed goal (−2, 2), a fixed route table keyed by the
/// target cell. The first target is the start cell's successor's exact centre, later targets
/// centre − 0.2·(u₁, u₂), the goal cell's target is (−2, 2). A cell missing from the table (only
/// off-route states, e.g. DAgger relabels) continues along the Q-iteration path to the goal
/// cell instead of the course's KeyError.
class CourseExpert final : public Expert {
 public:
  /// The controller in `options.mode`.
  explicit CourseExpert(const CourseExpertOptions& options = {});
  /// Allocates per-env state; env i draws from Rng(seed).split(i).
  void prepare(int n_envs, std::uint64_t seed) override;
  /// Starts env i's episode: draws the route (two_route) and resets the target, unless carry_over.
  void begin_episode(int i, std::span<const double> obs) override;
  /// The controller's action for env i at `obs` = [x, y, vx, vy].
  void act(int i, std::span<const double> obs, std::span<double> action) override;
  /// The route env i follows this episode.
  [[nodiscard]] CourseRoute route(int i) const;
  /// Env i's current control target (after the last act()).
  [[nodiscard]] Xy target(int i) const;
  /// Env i's current target cell.
  [[nodiscard]] Cell target_cell(int i) const;
  /// The successor table of `route` ((rows x cols) cell indices, −1 for walls and the goal cell).
  [[nodiscard]] const std::vector<int>& route_table(CourseRoute route) const;

 private:
  struct State {
    bool started = false;      // begin_episode seen (carry_over: ever)
    bool initialized = false;  // first act() done
    CourseRoute route = CourseRoute::left;
    int target_cell = -1;
    Xy target;
    bool approach = false;  // two_route: heading for the goal cell's centre before the goal
    core::RngState rng;
  };

  CourseExpertOptions options_;
  MazeMap maze_;
  std::vector<int> course_next_, left_next_, right_next_;  // (rows x cols)
  std::vector<State> state_;                               // (n_envs)
};

/// The route of a recorded pointmaze-course trajectory: the first of the cells (6,1) (left) and
/// (5,4) (right) that the ball's position enters. `observations` is (T x obs_dim) with x, y in
/// columns 0 and 1 (the course's 4-D layout, or the v3 8-D one on the MEDIUM map).
CourseRoute classify_course_route(std::span<const double> observations, int obs_dim);

/// Builds the Minari waypoint expert for a v3 env's map.
std::unique_ptr<Expert> make_waypoint_expert(MazeId maze, const WaypointOptions& options = {});
/// Builds the course controller.
std::unique_ptr<Expert> make_course_expert(const CourseExpertOptions& options = {});

}  // namespace mimic::envs::point_maze
