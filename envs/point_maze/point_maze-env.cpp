module;
#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
module mimic.envs.point_maze;
import :scratch;
import mimic.core;
import mimic.envs.api;
import mimic.physics.box2d;

namespace mimic::envs::point_maze {

namespace {

MazeMap options_map(const PointMazeOptions& o) {
  if (o.map.empty()) return MazeMap::builtin(o.maze);
  core::Expected<MazeMap> m = MazeMap::parse(o.map);
  if (!m) core::fail("PointMazeEnv: bad custom map: " + m.error().describe());
  return std::move(m.value());
}

std::string env_name(const PointMazeOptions& o) {
  std::string name = "pointmaze-" + (o.map.empty() ? std::string(maze_name(o.maze)) : std::string("custom"));
  if (o.reward_type == RewardType::dense) name += "-dense";
  return name;
}

}  // namespace

PointMazeEnv::PointMazeEnv(const PointMazeOptions& options)
    : options_(options), course_(false), maze_(options_map(options)) {
  core::check(options.max_steps >= 0, "PointMazeEnv: max_steps must be >= 0");
  for (const std::optional<Cell>& c : {options.goal_cell, options.reset_cell}) {
    core::check(!c || !maze_.is_wall(*c), "PointMazeEnv: goal_cell / reset_cell must be a free cell of the map");
  }
  spec_.name = env_name(options);
  spec_.obs_dim = 8;
  spec_.max_steps = options.max_steps > 0 ? options.max_steps
                    : options.map.empty() ? default_max_steps(options.maze)
                                          : 0;
  init_common(options.walls);
}

PointMazeEnv::PointMazeEnv(const CourseOptions& options) : course_(true), maze_(MazeMap::builtin(MazeId::medium)) {
  core::check(options.max_steps >= 0, "PointMazeEnv: max_steps must be >= 0");
  options_.maze = MazeId::medium;
  options_.continuing_task = false;
  options_.walls = options.walls;
  spec_.name = "pointmaze-course";
  spec_.obs_dim = 4;
  spec_.max_steps = options.max_steps;
  init_common(options.walls);
}

PointMazeEnv::~PointMazeEnv() = default;

void PointMazeEnv::init_common(bool walls) {
  spec_.act_dim = 2;
  spec_.nq = 2;
  spec_.nv = 2;
  spec_.aux_dim = 2;
  spec_.act_low = {-1.0, -1.0};
  spec_.act_high = {1.0, 1.0};
  spec_.dt = kDt;
  spec_.render_fps = 100;  // one frame per env step (dt = 0.01 s)
  spec_.reward_terms = {"sparse", "dense"};
  if (walls) loops_ = wall_loops(maze_, kWallInset);
  worlds_ = std::make_unique<WorldMaker>(loops_, walls);
}

Xy PointMazeEnv::goal(const EnvData& data, int i) const {
  core::check(i >= 0 && i < data.n_envs, "PointMazeEnv::goal: env index out of range");
  return Xy{data.aux[2 * i], data.aux[2 * i + 1]};
}

void PointMazeEnv::write_obs(EnvData& data, int i) const {
  const double x = data.qpos[2 * i], y = data.qpos[2 * i + 1];
  double* o = data.obs.data() + static_cast<std::size_t>(i) * spec_.obs_dim;
  o[0] = x;
  o[1] = y;
  o[2] = data.qvel[2 * i];
  o[3] = data.qvel[2 * i + 1];
  if (!course_) {
    o[4] = x;
    o[5] = y;
    o[6] = data.aux[2 * i];
    o[7] = data.aux[2 * i + 1];
  }
  // np.linalg.norm of a 2-vector: sqrt of the dot product (not hypot).
  const double dx = x - data.aux[2 * i], dy = y - data.aux[2 * i + 1];
  const double d = std::sqrt(dx * dx + dy * dy);
  data.distance[i] = d;
  data.success[i] = d <= kGoalRadius ? 1 : 0;
}

Xy PointMazeEnv::draw_goal(core::Rng& rng, bool use_goal_cell) const {
  // generate_target_goal + add_xy_position_noise: index, then noise x, then noise y.
  Xy g;
  if (use_goal_cell && options_.goal_cell) {
    g = maze_.cell_center(*options_.goal_cell);
  } else {
    const auto& c = maze_.goal_candidates();
    g = c[rng.below(c.size())];
  }
  const double s = maze_.scale();
  g.x += rng.uniform(-kPositionNoise, kPositionNoise) * s;
  g.y += rng.uniform(-kPositionNoise, kPositionNoise) * s;
  return g;
}

void PointMazeEnv::reset_model(EnvData& data, int i, core::Rng& rng) const {
  Xy goal, start;
  if (course_) {
    // The course env: fixed goal, start (−0.5, −2) + U(±0.25) per axis (x first).
    goal = kCourseGoal;
    start = kCourseStart;
    start.x += rng.uniform(-kPositionNoise, kPositionNoise);
    start.y += rng.uniform(-kPositionNoise, kPositionNoise);
  } else {
    goal = draw_goal(rng, true);
    const double s = maze_.scale();
    if (options_.reset_cell) {
      start = maze_.cell_center(*options_.reset_cell);
    } else {
      // generate_reset_pos: redraw while the un-noised candidate is within 0.5·s of the noisy goal.
      const auto& c = maze_.reset_candidates();
      start = goal;
      int draws = 0;
      while (std::sqrt((start.x - goal.x) * (start.x - goal.x) + (start.y - goal.y) * (start.y - goal.y)) <= 0.5 * s) {
        core::check(++draws < 100000, "PointMazeEnv: no reset candidate is further than 0.5 from the goal");
        start = c[rng.below(c.size())];
      }
    }
    start.x += rng.uniform(-kPositionNoise, kPositionNoise) * s;
    start.y += rng.uniform(-kPositionNoise, kPositionNoise) * s;
  }
  data.aux[2 * i] = goal.x;
  data.aux[2 * i + 1] = goal.y;
  data.qpos[2 * i] = physics::box2d::engine_round(start.x);
  data.qpos[2 * i + 1] = physics::box2d::engine_round(start.y);
  data.qvel[2 * i] = 0.0;
  data.qvel[2 * i + 1] = 0.0;
  write_obs(data, i);
}

void PointMazeEnv::set_state(EnvData& data, int i, std::span<const double> qpos, std::span<const double> qvel,
                             std::span<const double> aux) const {
  core::check(i >= 0 && i < data.n_envs, "PointMazeEnv::set_state: env index out of range");
  core::check(qpos.size() == 2 && qvel.size() == 2, "PointMazeEnv::set_state: qpos and qvel must have 2 values");
  core::check(aux.empty() || aux.size() == 2, "PointMazeEnv::set_state: aux (the goal) must be empty or 2 values");
  for (int k = 0; k < 2; ++k) {
    data.qpos[2 * i + k] = physics::box2d::engine_round(qpos[k]);
    data.qvel[2 * i + k] = physics::box2d::engine_round(qvel[k]);
    if (!aux.empty()) data.aux[2 * i + k] = aux[k];
  }
  write_obs(data, i);
}

std::unique_ptr<Env> make_point_maze(const PointMazeOptions& options) {
  return std::make_unique<PointMazeEnv>(options);
}

std::unique_ptr<Env> make_point_maze_course(const CourseOptions& options) {
  return std::make_unique<PointMazeEnv>(options);
}

std::vector<std::string> point_maze_env_names() {
  std::vector<std::string> names;
  for (MazeId id : {MazeId::umaze, MazeId::open, MazeId::medium, MazeId::large}) {
    names.push_back("pointmaze-" + std::string(maze_name(id)));
  }
  names.push_back("pointmaze-course");
  for (MazeId id : {MazeId::umaze, MazeId::open, MazeId::medium, MazeId::large}) {
    names.push_back("pointmaze-" + std::string(maze_name(id)) + "-dense");
  }
  for (MazeId id : {MazeId::open_diverse_g, MazeId::open_diverse_gr, MazeId::medium_diverse_g,
                    MazeId::medium_diverse_gr, MazeId::large_diverse_g, MazeId::large_diverse_gr}) {
    names.push_back("pointmaze-" + std::string(maze_name(id)));
    names.push_back("pointmaze-" + std::string(maze_name(id)) + "-dense");
  }
  return names;
}

core::Expected<std::unique_ptr<Env>> make_point_maze_env(std::string_view name) {
  if (name == "pointmaze-course") return make_point_maze_course();
  constexpr std::string_view kPrefix = "pointmaze-", kDense = "-dense";
  if (name.starts_with(kPrefix)) {
    std::string_view rest = name.substr(kPrefix.size());
    PointMazeOptions o;
    if (rest.ends_with(kDense)) {
      o.reward_type = RewardType::dense;
      rest.remove_suffix(kDense.size());
    }
    if (const std::optional<MazeId> id = maze_from_name(rest)) {
      o.maze = *id;
      return make_point_maze(o);
    }
  }
  std::string valid;
  for (const std::string& n : point_maze_env_names()) valid += (valid.empty() ? "" : ", ") + n;
  return core::make_error(core::ErrorCode::invalid_argument,
                          "unknown point maze env '" + std::string(name) + "'; valid: " + valid);
}

}  // namespace mimic::envs::point_maze
