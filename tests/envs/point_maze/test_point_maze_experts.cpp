#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.point_maze;

namespace pm = mimic::envs::point_maze;
using mimic::envs::EnvData;

namespace {

// Distance from the ball's surface to the nearest wall cell (negative: overlapping a wall box).
double clearance(const pm::MazeMap& m, pm::Xy p) {
  double best = 1e9;
  for (int i = 0; i < m.rows(); ++i) {
    for (int j = 0; j < m.cols(); ++j) {
      if (!m.is_wall({i, j})) continue;
      const pm::Xy c = m.cell_center({i, j});
      const double dx = std::max(0.0, std::abs(p.x - c.x) - 0.5), dy = std::max(0.0, std::abs(p.y - c.y) - 0.5);
      best = std::min(best, std::hypot(dx, dy));
    }
  }
  return best - pm::kBallRadius;
}

struct Outcome {
  int episodes = 0;
  int successes = 0;
  double min_clearance = 1e9;
  std::vector<pm::CourseRoute> drawn;       // course expert: the route it chose per episode
  std::vector<pm::CourseRoute> classified;  // classify_course_route of the recorded observations
  std::vector<pm::Cell> start_cells;
  double rate() const { return episodes ? static_cast<double>(successes) / episodes : 0.0; }
};

// Runs `episodes` episodes on `n_envs` auto-resetting envs with the expert labelling every step.
// Success = the episode terminated on the goal (continuing_task off) before the cap.
Outcome run(const mimic::envs::Env& env, mimic::envs::Expert& expert, int n_envs, int episodes, std::uint64_t seed,
            pm::CourseExpert* course = nullptr, bool track_clearance = false) {
  const auto& maze = static_cast<const pm::PointMazeEnv&>(env).maze();
  const int od = env.spec().obs_dim;
  EnvData d = env.make_data(n_envs);
  d.auto_reset = true;
  env.reset(d, seed);
  expert.prepare(n_envs, seed + 1000);
  std::vector<std::vector<double>> traj(n_envs);
  for (int i = 0; i < n_envs; ++i) {
    expert.begin_episode(i, env.obs(d, i));
    traj[i].assign(env.obs(d, i).begin(), env.obs(d, i).end());
  }
  Outcome out;
  std::vector<double> a(2 * n_envs);
  std::vector<pm::CourseRoute> route(n_envs);
  std::vector<pm::Cell> start(n_envs);
  for (int i = 0; i < n_envs; ++i) start[i] = maze.cell_of({d.qpos[2 * i], d.qpos[2 * i + 1]});
  while (out.episodes < episodes) {
    for (int i = 0; i < n_envs; ++i) {
      expert.act(i, env.obs(d, i), std::span<double>(a).subspan(2 * i, 2));
      if (course) route[i] = course->route(i);
    }
    env.step(d, a);
    for (int i = 0; i < n_envs; ++i) {
      const bool done = d.terminated[i] || d.truncated[i];
      const std::span<const double> last =
          done ? std::span<const double>(d.final_obs).subspan(i * od, od) : env.obs(d, i);
      traj[i].insert(traj[i].end(), last.begin(), last.end());
      if (track_clearance) out.min_clearance = std::min(out.min_clearance, clearance(maze, {last[0], last[1]}));
      if (!done) continue;
      if (out.episodes < episodes) {
        out.episodes += 1;
        out.successes += d.terminated[i] && d.success[i] ? 1 : 0;
        out.drawn.push_back(route[i]);
        out.classified.push_back(pm::classify_course_route(traj[i], od));
        out.start_cells.push_back(start[i]);
      }
      expert.begin_episode(i, env.obs(d, i));
      traj[i].assign(env.obs(d, i).begin(), env.obs(d, i).end());
      start[i] = maze.cell_of({d.qpos[2 * i], d.qpos[2 * i + 1]});
    }
  }
  return out;
}

}  // namespace

// Gymnasium-Robotics v3 maps with continuing_task off: the Minari planner reaches the goal within
// the cap (300 / 300 / 600 / 800) in at least 99 % of seeded episodes on every map.
TEST(PointMazeExperts, WaypointPlannerSucceedsOnEveryMap) {
  for (pm::MazeId id : {pm::MazeId::umaze, pm::MazeId::open, pm::MazeId::medium, pm::MazeId::large}) {
    pm::PointMazeOptions o;
    o.maze = id;
    o.continuing_task = false;
    pm::PointMazeEnv env(o);
    pm::WaypointExpert expert(env.maze());
    const Outcome r = run(env, expert, 50, 1000, 11, nullptr, true);
    std::printf("waypoint planner on %s: %d / %d episodes reach the goal (%.1f %%), min wall clearance %.4f m\n",
                std::string(pm::maze_name(id)).c_str(), r.successes, r.episodes, 100.0 * r.rate(), r.min_clearance);
    EXPECT_GE(r.rate(), 0.99) << pm::maze_name(id);
  }
}

TEST(PointMazeExperts, WaypointPlannerWithActionNoiseStillMostlySucceeds) {
  pm::PointMazeOptions o;
  o.maze = pm::MazeId::medium;
  o.continuing_task = false;
  pm::PointMazeEnv env(o);
  pm::WaypointOptions w;
  w.action_noise = 0.5;  // the Minari dataset script's σ
  pm::WaypointExpert expert(env.maze(), w);
  const Outcome r = run(env, expert, 50, 500, 12);
  std::printf("waypoint planner on medium with N(0, 0.5^2) action noise: %.1f %%\n", 100.0 * r.rate());
  EXPECT_GE(r.rate(), 0.9);
}

TEST(PointMazeExperts, WaypointPlannerFollowsTheMovingGoalOfAContinuingTask) {
  pm::PointMazeOptions o;
  o.maze = pm::MazeId::medium;
  o.reset_target = true;  // continuing, a new goal after each success
  pm::PointMazeEnv env(o);
  pm::WaypointExpert expert(env.maze());
  auto d = env.make_data(4);
  env.reset(d, 21);
  expert.prepare(4, 1);
  for (int i = 0; i < 4; ++i) expert.begin_episode(i, env.obs(d, i));
  std::vector<double> a(8);
  double successes = 0;
  for (int t = 0; t < 600; ++t) {
    for (int i = 0; i < 4; ++i) expert.act(i, env.obs(d, i), std::span<double>(a).subspan(2 * i, 2));
    env.step(d, a);
    for (int i = 0; i < 4; ++i) successes += d.success[i];
  }
  // Several goals reached per env: the planner replans whenever desired_goal moves.
  EXPECT_GT(successes, 4 * 3);
}

TEST(PointMazeExperts, CourseControllerSucceedsAndAlwaysTakesTheLeftRoute) {
  pm::PointMazeEnv env(pm::CourseOptions{});
  pm::CourseExpert expert;
  const Outcome r = run(env, expert, 50, 1000, 31, &expert, true);
  int left = 0;
  for (pm::CourseRoute c : r.classified) left += c == pm::CourseRoute::left;
  std::printf("course controller: %.1f %% success, %d / %d left, min wall clearance %.4f m\n", 100.0 * r.rate(), left,
              r.episodes, r.min_clearance);
  EXPECT_GE(r.rate(), 0.99);
  EXPECT_EQ(left, r.episodes);
  // Faithful to the course: its last leg, from (3,2)'s waypoint straight to (−2, 2), slides
  // along the face of wall (3,1) in about a quarter of the episodes (frictionless, a few mm).
  EXPECT_GT(r.min_clearance, -0.02);
}

// two_route: left or right with p = 0.5 independently of the start; the recorded trajectory's
// classification matches the route drawn; both routes reach the goal from both start cells
// without touching a wall.
TEST(PointMazeExperts, TwoRouteModeSplitsTheRoutesEvenly) {
  pm::PointMazeEnv env(pm::CourseOptions{});
  pm::CourseExpertOptions o;
  o.mode = pm::CourseMode::two_route;
  pm::CourseExpert expert(o);
  const int n = 2000;
  const Outcome r = run(env, expert, 50, n, 41, &expert, true);
  int right = 0, agree = 0, right_given[2] = {0, 0}, starts[2] = {0, 0};
  for (int e = 0; e < r.episodes; ++e) {
    right += r.drawn[e] == pm::CourseRoute::right;
    agree += r.drawn[e] == r.classified[e];
    const int s = r.start_cells[e].row == 5 ? 0 : 1;
    starts[s] += 1;
    right_given[s] += r.drawn[e] == pm::CourseRoute::right;
  }
  const double p = static_cast<double>(right) / r.episodes;
  std::printf(
      "two-route: %.1f %% success, right %.1f %% (start (5,3): %.1f %%, (6,3): %.1f %%), "
      "classification agrees %d / %d, min wall clearance %.4f m\n",
      100.0 * r.rate(), 100.0 * p, 100.0 * right_given[0] / starts[0], 100.0 * right_given[1] / starts[1], agree,
      r.episodes, r.min_clearance);
  EXPECT_GE(r.rate(), 0.99);
  EXPECT_NEAR(p, 0.5, 4.0 * std::sqrt(0.25 / n));
  for (int s = 0; s < 2; ++s) {
    ASSERT_GT(starts[s], n / 4);
    EXPECT_NEAR(static_cast<double>(right_given[s]) / starts[s], 0.5, 4.0 * std::sqrt(0.25 / starts[s]));
  }
  EXPECT_EQ(agree, r.episodes);
  EXPECT_GT(r.min_clearance, 0.0);
}

TEST(PointMazeExperts, ClassifyRouteUsesTheFirstCorridorCellEntered) {
  // (x, y, vx, vy) rows: (5,3) -> (6,3) -> (6,2) -> (6,1) ...
  const std::vector<double> left = {-0.5, -1.8, 0,    0,    -0.5, -2.5, 0,   0,    -1.5, -2.5,
                                    0,    0,    -2.5, -2.5, 0,    0,    0.5, -1.5, 0,    0};
  EXPECT_EQ(pm::classify_course_route(left, 4), pm::CourseRoute::left);
  const std::vector<double> right = {-0.5, -2.2, 0, 0, -0.5, -1.5, 0, 0, 0.5, -1.5, 0, 0, -2.5, -2.5, 0, 0};
  EXPECT_EQ(pm::classify_course_route(right, 4), pm::CourseRoute::right);
  const std::vector<double> none = {-0.5, -2.2, 0, 0, -0.5, -1.5, 0, 0};
  EXPECT_EQ(pm::classify_course_route(none, 4), pm::CourseRoute::unknown);
  EXPECT_EQ(pm::classify_course_route({}, 4), pm::CourseRoute::unknown);
  EXPECT_EQ(pm::course_route_name(pm::CourseRoute::right), "right");
}

// The course's never-reset controller: once its target is the goal cell, the next episode's
// labels point straight at the goal.
TEST(PointMazeExperts, CarryOverKeepsTheGoalTargetAcrossEpisodes) {
  pm::PointMazeEnv env(pm::CourseOptions{});
  for (bool carry : {false, true}) {
    pm::CourseExpertOptions o;
    o.carry_over = carry;
    pm::CourseExpert expert(o);
    expert.prepare(1, 3);
    auto d = env.make_data(1);
    env.reset(d, 4);
    expert.begin_episode(0, env.obs(d, 0));
    std::vector<double> a(2);
    for (int t = 0; t < 300 && !d.terminated[0]; ++t) {
      expert.act(0, env.obs(d, 0), a);
      env.step(d, a);
    }
    ASSERT_TRUE(d.terminated[0]);
    env.reset(d, 5);
    expert.begin_episode(0, env.obs(d, 0));
    expert.act(0, env.obs(d, 0), a);
    const bool at_goal = expert.target(0).x == -2.0 && expert.target(0).y == 2.0;
    EXPECT_EQ(at_goal, carry);
    if (carry) {
      const auto o4 = env.obs(d, 0);
      EXPECT_EQ(a[0], std::clamp(10.0 * (-2.0 - o4[0]) - o4[2], -1.0, 1.0));
      EXPECT_EQ(a[1], std::clamp(10.0 * (2.0 - o4[1]) - o4[3], -1.0, 1.0));
    }
  }
}

// Off-route states (DAgger relabels) never crash: the table falls back to the planner's path.
TEST(PointMazeExperts, CourseControllerReachesTheGoalFromEveryFreeCell) {
  pm::PointMazeEnv env(pm::CourseOptions{});
  const pm::MazeMap& m = env.maze();
  for (pm::CourseMode mode : {pm::CourseMode::course, pm::CourseMode::two_route}) {
    pm::CourseExpertOptions o;
    o.mode = mode;
    pm::CourseExpert expert(o);
    expert.prepare(1, 9);
    for (int i = 0; i < m.rows(); ++i) {
      for (int j = 0; j < m.cols(); ++j) {
        if (m.is_wall({i, j})) continue;
        auto d = env.make_data(1);
        env.reset(d, 0);
        const pm::Xy c = m.cell_center({i, j});
        const std::vector<double> q = {c.x, c.y}, v = {0.0, 0.0};
        env.set_state(d, 0, q, v);
        expert.begin_episode(0, env.obs(d, 0));
        std::vector<double> a(2);
        int t = 0;
        for (; t < 300 && !d.success[0]; ++t) {
          expert.act(0, env.obs(d, 0), a);
          env.step(d, a);
        }
        EXPECT_TRUE(d.success[0]) << "from cell (" << i << ", " << j << ")";
      }
    }
  }
}

TEST(PointMazeExperts, ExpertRandomnessComesFromThePrepareSeed) {
  pm::PointMazeEnv env(pm::CourseOptions{});
  auto actions = [&](std::uint64_t seed) {
    pm::CourseExpertOptions o;
    o.mode = pm::CourseMode::two_route;
    o.waypoint.action_noise = 0.1;
    pm::CourseExpert expert(o);
    const Outcome r = run(env, expert, 4, 8, 3, &expert);
    std::vector<int> routes;
    for (auto c : r.drawn) routes.push_back(static_cast<int>(c));
    expert.prepare(1, seed);
    auto d = env.make_data(1);
    env.reset(d, 1);
    expert.begin_episode(0, env.obs(d, 0));
    std::vector<double> out, a(2);
    for (int t = 0; t < 100; ++t) {
      expert.act(0, env.obs(d, 0), a);
      out.insert(out.end(), a.begin(), a.end());
      env.step(d, a);
    }
    return out;
  };
  EXPECT_EQ(actions(5), actions(5));
  EXPECT_NE(actions(5), actions(6));
}

TEST(PointMazeExperts, PlannerWorksOnTheCourseEnvWithAFixedGoal) {
  pm::PointMazeEnv env(pm::CourseOptions{});
  pm::WaypointExpert expert(env.maze(), {}, pm::kCourseGoal);
  const Outcome r = run(env, expert, 20, 200, 51);
  std::printf("waypoint planner on pointmaze-course: %.1f %%\n", 100.0 * r.rate());
  EXPECT_GE(r.rate(), 0.99);
}
