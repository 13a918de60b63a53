// Registers the pointmaze-* names (see mimic.envs.registry's :plugin partition). Compiled into
// mimic.envs.all through REGISTER in CMakeLists.txt, not into this module's library.
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.point_maze;
import mimic.envs.registry;

namespace mimic::envs::registry {
namespace pm = point_maze;
namespace {

MazeLayout layout(const pm::MazeMap& map) {
  MazeLayout m;
  m.rows = map.rows();
  m.cols = map.cols();
  m.scale = map.scale();
  m.walls = map.wall_mask();
  return m;
}

// "pointmaze-<map>[-dense]" -> the v3 options (the module's own naming).
std::optional<pm::PointMazeOptions> v3_options(std::string_view name) {
  constexpr std::string_view kPrefix = "pointmaze-", kDense = "-dense";
  if (!name.starts_with(kPrefix)) return std::nullopt;
  std::string_view rest = name.substr(kPrefix.size());
  pm::PointMazeOptions o;
  if (rest.ends_with(kDense)) {
    o.reward_type = pm::RewardType::dense;
    rest.remove_suffix(kDense.size());
  }
  const auto id = pm::maze_from_name(rest);
  if (!id) return std::nullopt;
  o.maze = *id;
  return o;
}

core::Expected<pm::PointMazeOptions> parse_v3(const EnvInfo& info, pm::PointMazeOptions o, const EnvOptions& options) {
  auto kv = parse_params(info, options.params);
  if (!kv) return kv.error();
  if (options.max_steps > 0) o.max_steps = options.max_steps;
  for (const auto& [key, value] : *kv) {
    auto b = param_bool(info, key, value);
    if (!b) return b.error();
    (key == "continuing_task" ? o.continuing_task : o.reset_target) = *b;
  }
  return o;
}

pm::WaypointOptions waypoint(double noise) {
  pm::WaypointOptions w;
  w.action_noise = noise;
  return w;
}

Entry v3_entry(const std::string& name, const pm::PointMazeOptions& base) {
  Entry e;
  e.info.name = name;
  e.info.summary = "Gymnasium-Robotics PointMaze v3 (" + std::string(pm::maze_name(base.maze)) +
                   (base.reward_type == pm::RewardType::dense ? ", dense reward" : ", sparse reward") +
                   "), obs [x, y, vx, vy, achieved_goal, desired_goal]";
  e.info.family = EnvFamily::point_maze;
  e.info.maze = layout(pm::MazeMap::builtin(base.maze));
  e.info.goal_offset = 0;  // aux = goal (x, y)
  e.info.expert_modes = {"waypoint"};
  e.info.params = {"continuing_task=0|1", "reset_target=0|1"};
  e.info.obs_layout = {{"observation", 4}, {"achieved_goal", 2}, {"desired_goal", 2}};
  const EnvInfo info = e.info;
  e.make_env = [info, base](const EnvOptions& options) -> core::Expected<std::unique_ptr<Env>> {
    auto o = parse_v3(info, base, options);
    if (!o) return o.error();
    return pm::make_point_maze(*o);
  };
  e.make_expert = [info, base](std::string_view, const EnvOptions& options,
                               double noise) -> core::Expected<std::unique_ptr<Expert>> {
    auto o = parse_v3(info, base, options);
    if (!o) return o.error();
    return pm::make_waypoint_expert(base.maze, waypoint(noise));
  };
  return e;
}

Entry course_entry() {
  Entry e;
  e.info.name = "pointmaze-course";
  e.info.summary =
      "the course's fixed-goal MEDIUM maze: goal (-2, 2), start (-0.5, -2) +- 0.25, obs [x, y, vx, vy], "
      "300 steps, terminates on success";
  e.info.family = EnvFamily::point_maze;
  e.info.maze = layout(pm::MazeMap::builtin(pm::MazeId::medium));
  e.info.goal_offset = 0;
  // course: the course's route table, reset every episode (documented deviation); course-carry-over:
  // the course's never-reset controller; two-route: left/right corridor with p = 0.5;
  // waypoint: the Minari planner towards the fixed goal.
  e.info.expert_modes = {"course", "course-carry-over", "two-route", "waypoint"};
  e.info.route_label = [](std::span<const double> observations, int obs_dim) {
    return std::string(pm::course_route_name(pm::classify_course_route(observations, obs_dim)));
  };
  const EnvInfo info = e.info;
  e.make_env = [info](const EnvOptions& options) -> core::Expected<std::unique_ptr<Env>> {
    auto kv = parse_params(info, options.params);
    if (!kv) return kv.error();
    pm::CourseOptions o;
    if (options.max_steps > 0) o.max_steps = options.max_steps;
    return pm::make_point_maze_course(o);
  };
  e.make_expert = [](std::string_view mode, const EnvOptions&,
                     double noise) -> core::Expected<std::unique_ptr<Expert>> {
    if (mode == "waypoint") {
      return std::unique_ptr<Expert>(std::make_unique<pm::WaypointExpert>(pm::MazeMap::builtin(pm::MazeId::medium),
                                                                          waypoint(noise), pm::kCourseGoal));
    }
    pm::CourseExpertOptions o;
    o.mode = mode == "two-route" ? pm::CourseMode::two_route : pm::CourseMode::course;
    o.carry_over = mode == "course-carry-over";
    o.waypoint = waypoint(noise);
    return pm::make_course_expert(o);
  };
  return e;
}

std::vector<Entry> entries() {
  // The module's names, in its order (the five first, then -dense and the diverse maps).
  std::vector<Entry> table;
  for (const std::string& name : pm::point_maze_env_names()) {
    if (name == "pointmaze-course") {
      table.push_back(course_entry());
    } else if (const auto o = v3_options(name)) {
      table.push_back(v3_entry(name, *o));
    }
  }
  return table;
}

[[maybe_unused]] const bool kRegistered = add_envs("mimic.envs.point_maze", 30, entries());

}  // namespace
}  // namespace mimic::envs::registry
