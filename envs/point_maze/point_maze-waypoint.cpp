module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>
module mimic.envs.point_maze;
import mimic.core;
import mimic.envs.api;

namespace mimic::envs::point_maze {

namespace {

double norm2(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

}  // namespace

WaypointExpert::WaypointExpert(const MazeMap& maze, const WaypointOptions& options, std::optional<Xy> fixed_goal)
    : maze_(maze), options_(options), fixed_goal_(fixed_goal), planner_(maze) {
  core::check(options.action_noise >= 0.0 && std::isfinite(options.action_noise),
              "WaypointExpert: action_noise must be >= 0 and finite");
}

void WaypointExpert::prepare(int n_envs, std::uint64_t seed) {
  core::check(n_envs > 0, "WaypointExpert::prepare: n_envs must be > 0");
  const core::Rng root(seed);
  state_.assign(static_cast<std::size_t>(n_envs), State{});
  for (int i = 0; i < n_envs; ++i) {
    state_[i].next.assign(static_cast<std::size_t>(maze_.rows()) * maze_.cols(), -1);
    state_[i].rng = root.split(static_cast<std::uint64_t>(i)).state();
  }
}

void WaypointExpert::begin_episode(int i, std::span<const double>) {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "WaypointExpert: env index out of range (prepare first)");
  state_[i].planned = false;
}

void WaypointExpert::plan(State& s, Xy pos, Xy goal) {
  const Cell start = maze_.cell_of(pos), goal_cell = maze_.cell_of(goal);
  s.planned = true;
  s.goal = goal;
  const bool inside = !maze_.is_wall(start) && !maze_.is_wall(goal_cell);
  s.goal_cell = inside ? planner_.index(goal_cell) : -1;
  if (inside && planner_.plan(start, goal_cell, s.next)) {
    s.target_cell = s.next[planner_.index(start)];
    s.target = maze_.cell_center({s.target_cell / maze_.cols(), s.target_cell % maze_.cols()});
  } else {
    // No path (a position inside a wall or off the map, which the env never produces): head
    // straight for the goal rather than fail.
    s.target_cell = s.goal_cell;
    s.target = goal;
  }
}

void WaypointExpert::act(int i, std::span<const double> obs, std::span<double> action) {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "WaypointExpert: env index out of range (prepare first)");
  core::check(action.size() == 2, "WaypointExpert: action must have 2 values");
  State& s = state_[i];
  Xy pos, goal, vel;
  if (fixed_goal_) {
    core::check(obs.size() >= 4, "WaypointExpert: observation must be [x, y, vx, vy]");
    pos = {obs[0], obs[1]};
    goal = *fixed_goal_;
  } else {
    core::check(obs.size() == 8, "WaypointExpert: observation must be the 8-D PointMaze v3 layout");
    pos = {obs[4], obs[5]};   // achieved_goal
    goal = {obs[6], obs[7]};  // desired_goal
  }
  vel = {obs[2], obs[3]};
  if (!s.planned || norm2(s.goal.x - goal.x, s.goal.y - goal.y) > 1e-3) plan(s, pos, goal);

  core::Rng rng = core::Rng::from_state(s.rng);
  if (norm2(s.target.x - pos.x, s.target.y - pos.y) <= options_.threshold && s.target_cell != s.goal_cell) {
    s.target_cell = s.next[s.target_cell];
    if (s.target_cell == s.goal_cell || s.target_cell < 0) {
      s.target_cell = s.goal_cell;
      s.target = goal;
    } else {
      const Xy c = maze_.cell_center({s.target_cell / maze_.cols(), s.target_cell % maze_.cols()});
      const double u1 = options_.fixed_u ? *options_.fixed_u : rng.uniform();
      const double u2 = options_.fixed_u ? *options_.fixed_u : rng.uniform();
      s.target = {c.x - u1 * options_.waypoint_noise, c.y - u2 * options_.waypoint_noise};
    }
  }
  double a[2] = {options_.p_gain * (s.target.x - pos.x) + options_.d_gain * vel.x,
                 options_.p_gain * (s.target.y - pos.y) + options_.d_gain * vel.y};
  for (int k = 0; k < 2; ++k) {
    a[k] = std::clamp(a[k], -1.0, 1.0);
    if (options_.action_noise > 0.0) a[k] = std::clamp(a[k] + options_.action_noise * rng.normal(), -1.0, 1.0);
    action[k] = a[k];
  }
  s.rng = rng.state();
}

Xy WaypointExpert::target(int i) const {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "WaypointExpert: env index out of range");
  return state_[i].target;
}

Cell WaypointExpert::target_cell(int i) const {
  core::check(i >= 0 && i < static_cast<int>(state_.size()), "WaypointExpert: env index out of range");
  const int c = state_[i].target_cell;
  return c < 0 ? Cell{-1, -1} : Cell{c / maze_.cols(), c % maze_.cols()};
}

std::unique_ptr<Expert> make_waypoint_expert(MazeId maze, const WaypointOptions& options) {
  return std::make_unique<WaypointExpert>(MazeMap::builtin(maze), options);
}

}  // namespace mimic::envs::point_maze
