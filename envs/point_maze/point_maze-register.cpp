// Registers the pointmaze-* names and draws them (see mimic.envs.registry's :plugin partition). Compiled into
// mimic.envs.all through REGISTER in CMakeLists.txt, not into this module's library.
#include <cstddef>
#include <cstdint>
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

// Top down: the walls, the goal and its success radius, the path since the reset and the ball.
// qpos = [x, y]; the goal is (x, y) at `goal_offset` in aux.
class MazeScene final : public Scene {
 public:
  MazeScene(const pm::MazeMap& map, int goal_offset)
      : rows_(map.rows()), cols_(map.cols()), scale_(map.scale()), walls_(map.wall_mask()), goal_offset_(goal_offset) {}

  [[nodiscard]] core::Expected<void> check(const EnvSpec& spec) const override {
    if (spec.nq >= 2) return {};
    return core::make_error(core::ErrorCode::mismatch,
                            "env " + spec.name + " has nq " + std::to_string(spec.nq) + ", the renderer needs 2");
  }
  [[nodiscard]] View view() const override {
    const double w = cols_ * scale_, h = rows_ * scale_;
    return {-w / 2, w / 2, -h / 2, h / 2};
  }
  [[nodiscard]] Rgb background() const override { return {0.97, 0.96, 0.92}; }

  void draw(Canvas& c, const EnvSpec& spec, const EnvData& data, int i, int step) override {
    constexpr Rgb kWall{0.35, 0.37, 0.42}, kTarget{0.9, 0.2, 0.2}, kBall{0.0, 0.45, 0.85};
    const double* qpos = data.qpos.data() + static_cast<std::size_t>(i) * spec.nq;
    if (step == 0) trail_.clear();
    trail_.push_back(qpos[0]);
    trail_.push_back(qpos[1]);
    draw_walls(c, kWall);
    if (goal_offset_ >= 0 && goal_offset_ + 2 <= spec.aux_dim) {
      const double* goal = data.aux.data() + static_cast<std::size_t>(i) * spec.aux_dim + goal_offset_;
      c.dashed_ring(goal[0], goal[1], 0.45, kTarget);  // success radius
      c.disc(goal[0], goal[1], 0.1, kTarget);
    }
    c.polyline(trail_, 2 * c.unit(), kBall, 0.45);
    c.disc(qpos[0], qpos[1], 0.1, kBall);
  }

 private:
  // Cell (i, j) is centred at docs/environments.md §4.2's (x, y).
  void draw_walls(Canvas& c, Rgb colour) {
    const double u = c.unit();
    rects_.clear();
    for (int i = 0; i < rows_; ++i) {
      for (int j = 0; j < cols_; ++j) {
        if (!walls_[static_cast<std::size_t>(i * cols_ + j)]) continue;
        const double x = (j + 0.5) * scale_ - cols_ * scale_ / 2, y = rows_ * scale_ / 2 - (i + 0.5) * scale_;
        // A hairline overlap so neighbouring wall cells merge without seams.
        rects_.insert(rects_.end(), {x - scale_ / 2 - u / 2, y - scale_ / 2 - u / 2, scale_ + u, scale_ + u});
      }
    }
    c.fill_rects(rects_, colour);
  }

  int rows_, cols_;
  double scale_;
  std::vector<std::uint8_t> walls_;
  int goal_offset_;
  std::vector<double> trail_;  // (points x 2) since the last reset
  std::vector<double> rects_;  // scratch: the wall rectangles
};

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
  e.info.goal_offset = 0;  // aux = goal (x, y)
  e.info.make_scene = [maze = base.maze] {
    return std::unique_ptr<Scene>(std::make_unique<MazeScene>(pm::MazeMap::builtin(maze), 0));
  };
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
  e.info.goal_offset = 0;
  e.info.make_scene = [] {
    return std::unique_ptr<Scene>(std::make_unique<MazeScene>(pm::MazeMap::builtin(pm::MazeId::medium), 0));
  };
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
