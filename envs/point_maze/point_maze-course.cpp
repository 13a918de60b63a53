module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <utility>
#include <vector>
module mimic.envs.point_maze;
import mimic.core;
import mimic.envs.api;

namespace mimic::envs::point_maze {

namespace {

constexpr Cell kGoalCell{2, 2};
constexpr Cell kLeftMarker{6, 1};   // first cell of the left corridor
constexpr Cell kRightMarker{5, 4};  // first cell of the right corridor

using Route = std::vector<std::pair<Cell, Cell>>;

// The course's EXPERT_PATH (pointmaze_expert.py), cell -> next cell. From both start cells it
// is the left route; its (5,4) and (3,4) rows are never reached from a course start.
const Route kCoursePath = {{{5, 3}, {6, 3}}, {{6, 3}, {6, 1}}, {{6, 1}, {4, 1}}, {{4, 1}, {4, 2}},
                           {{4, 2}, {3, 2}}, {{3, 2}, {2, 2}}, {{5, 4}, {3, 4}}, {{3, 4}, {3, 2}}};
// two_route tables. Left is the course's route; right is the course's RIGHT_PATH, where a start in
// (5,3) goes straight to (5,4) and a start in (6,3) first climbs to (5,3)'s centre, so neither
// start cuts the corner of wall (6,4) or (4,3).
const Route kLeftPath = {{{5, 3}, {6, 3}}, {{6, 3}, {6, 1}}, {{6, 1}, {4, 1}},
                         {{4, 1}, {4, 2}}, {{4, 2}, {3, 2}}, {{3, 2}, {2, 2}}};
const Route kRightPath = {{{6, 3}, {5, 3}}, {{5, 3}, {5, 4}}, {{5, 4}, {3, 4}}, {{3, 4}, {3, 2}}, {{3, 2}, {2, 2}}};

// A successor for every free cell: the table's entry where it has one, otherwise the
// Q-iteration path's next cell towards the goal cell (so an off-route state never has no target).
std::vector<int> successor_table(const MazeMap& maze, const Route& route) {
  QIterationPlanner planner(maze);
  const int n = maze.rows() * maze.cols();
  std::vector<int> table(static_cast<std::size_t>(n), -1), next(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < maze.rows(); ++i) {
    for (int j = 0; j < maze.cols(); ++j) {
      const Cell c{i, j};
      if (maze.is_wall(c) || c == kGoalCell) continue;
      if (planner.plan(c, kGoalCell, next)) table[planner.index(c)] = next[planner.index(c)];
    }
  }
  for (const auto& [from, to] : route) table[planner.index(from)] = planner.index(to);
  return table;
}

}  // namespace

std::string_view course_route_name(CourseRoute route) {
  switch (route) {
    case CourseRoute::left:
      return "left";
    case CourseRoute::right:
      return "right";
    case CourseRoute::unknown:
      return "unknown";
  }
  return "unknown";
}

CourseExpert::CourseExpert(const CourseExpertOptions& options)
    : options_(options), maze_(MazeMap::builtin(MazeId::medium)) {
  core::check(options.right_probability >= 0.0 && options.right_probability <= 1.0,
              "CourseExpert: right_probability must be in [0, 1]");
  core::check(options.waypoint.action_noise >= 0.0 && std::isfinite(options.waypoint.action_noise),
              "CourseExpert: action_noise must be >= 0 and finite");
  course_next_ = successor_table(maze_, kCoursePath);
  left_next_ = successor_table(maze_, kLeftPath);
  right_next_ = successor_table(maze_, kRightPath);
}

void CourseExpert::prepare(int n_envs, std::uint64_t seed) {
  core::check(n_envs > 0, "CourseExpert::prepare: n_envs must be > 0");
  const core::Rng root(seed);
  state_.assign(static_cast<std::size_t>(n_envs), State{});
  for (int i = 0; i < n_envs; ++i) state_[i].rng = root.split(static_cast<std::uint64_t>(i)).state();
}

void CourseExpert::begin_episode(int i, std::span<const double>) {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "CourseExpert: env index out of range (prepare first)");
  State& s = state_[i];
  if (options_.carry_over && s.started) return;  // the course's controller is never reset
  s.started = true;
  s.initialized = false;
  if (options_.mode == CourseMode::two_route) {
    core::Rng rng = core::Rng::from_state(s.rng);
    s.route = rng.uniform() < options_.right_probability ? CourseRoute::right : CourseRoute::left;
    s.rng = rng.state();
  } else {
    s.route = CourseRoute::left;
  }
}

const std::vector<int>& CourseExpert::route_table(CourseRoute route) const {
  if (options_.mode == CourseMode::course) return course_next_;
  return route == CourseRoute::right ? right_next_ : left_next_;
}

void CourseExpert::act(int i, std::span<const double> obs, std::span<double> action) {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "CourseExpert: env index out of range (prepare first)");
  core::check(obs.size() >= 4 && action.size() == 2, "CourseExpert: obs must be [x, y, vx, vy], action 2 values");
  State& s = state_[i];
  if (!s.started) begin_episode(i, obs);
  const std::vector<int>& next = route_table(s.route);
  const WaypointOptions& w = options_.waypoint;
  const Xy pos{obs[0], obs[1]}, vel{obs[2], obs[3]};
  const int goal = kGoalCell.row * maze_.cols() + kGoalCell.col;
  auto center = [&](int c) { return maze_.cell_center({c / maze_.cols(), c % maze_.cols()}); };
  if (!s.initialized) {
    // First call: the start cell's successor, its exact centre (the goal itself if it is the goal cell).
    s.initialized = true;
    const Cell c = maze_.cell_of(pos);
    const int k = maze_.is_wall(c) ? -1 : c.row * maze_.cols() + c.col;
    s.target_cell = (k < 0 || k == goal || next[k] < 0) ? goal : next[k];
    s.target = s.target_cell == goal ? kCourseGoal : center(s.target_cell);
    s.approach = false;
  }
  core::Rng rng = core::Rng::from_state(s.rng);
  auto noisy_center = [&](int cell) {
    const Xy c = center(cell);
    const double u1 = w.fixed_u ? *w.fixed_u : rng.uniform();
    const double u2 = w.fixed_u ? *w.fixed_u : rng.uniform();
    return Xy{c.x - w.waypoint_noise * u1, c.y - w.waypoint_noise * u2};
  };
  const double dx = s.target.x - pos.x, dy = s.target.y - pos.y;
  if (std::sqrt(dx * dx + dy * dy) <= w.threshold) {
    if (s.target_cell != goal) {
      // Keyed by the target cell, not the ball's cell.
      s.target_cell = next[s.target_cell] < 0 ? goal : next[s.target_cell];
      if (s.target_cell != goal) {
        s.target = noisy_center(s.target_cell);
      } else if (options_.mode == CourseMode::two_route) {
        // The course's last leg, (3,2)'s waypoint straight to the corner (−2, 2), runs along the
        // face of wall (3,1) and grazes it; two_route first climbs to the goal cell's centre.
        s.target = noisy_center(goal);
        s.approach = true;
      } else {
        s.target = kCourseGoal;
      }
    } else if (s.approach) {
      s.approach = false;
      s.target = kCourseGoal;
    }
  }
  double a[2] = {w.p_gain * (s.target.x - pos.x) + w.d_gain * vel.x,
                 w.p_gain * (s.target.y - pos.y) + w.d_gain * vel.y};
  for (int k = 0; k < 2; ++k) {
    a[k] = std::clamp(a[k], -1.0, 1.0);
    if (w.action_noise > 0.0) a[k] = std::clamp(a[k] + w.action_noise * rng.normal(), -1.0, 1.0);
    action[k] = a[k];
  }
  s.rng = rng.state();
}

CourseRoute CourseExpert::route(int i) const {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "CourseExpert: env index out of range");
  return state_[i].route;
}

Xy CourseExpert::target(int i) const {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "CourseExpert: env index out of range");
  return state_[i].target;
}

Cell CourseExpert::target_cell(int i) const {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "CourseExpert: env index out of range");
  const int c = state_[i].target_cell;
  return c < 0 ? Cell{-1, -1} : Cell{c / maze_.cols(), c % maze_.cols()};
}

CourseRoute classify_course_route(std::span<const double> observations, int obs_dim) {
  core::check(obs_dim >= 2 && observations.size() % static_cast<std::size_t>(obs_dim) == 0,
              "classify_course_route: observations must be (T x obs_dim) with obs_dim >= 2");
  const MazeMap maze = MazeMap::builtin(MazeId::medium);
  for (std::size_t t = 0; t < observations.size(); t += static_cast<std::size_t>(obs_dim)) {
    const Cell c = maze.cell_of({observations[t], observations[t + 1]});
    if (c == kLeftMarker) return CourseRoute::left;
    if (c == kRightMarker) return CourseRoute::right;
  }
  return CourseRoute::unknown;
}

std::unique_ptr<Expert> make_course_expert(const CourseExpertOptions& options) {
  return std::make_unique<CourseExpert>(options);
}

}  // namespace mimic::envs::point_maze
