#include <gtest/gtest.h>

#include <cmath>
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

pm::PointMazeOptions opts(pm::MazeId id) {
  pm::PointMazeOptions o;
  o.maze = id;
  return o;
}

}  // namespace

TEST(PointMazeEnv, SpecsFollowTheOriginals) {
  for (auto [id, cap] : {std::pair{pm::MazeId::umaze, 300}, std::pair{pm::MazeId::open, 300},
                         std::pair{pm::MazeId::medium, 600}, std::pair{pm::MazeId::large, 800}}) {
    pm::PointMazeEnv env(opts(id));
    EXPECT_EQ(env.spec().obs_dim, 8);
    EXPECT_EQ(env.spec().act_dim, 2);
    EXPECT_EQ(env.spec().nq, 2);
    EXPECT_EQ(env.spec().aux_dim, 2);
    EXPECT_EQ(env.spec().max_steps, cap);
    EXPECT_EQ(env.spec().dt, 0.01);
    EXPECT_EQ(env.spec().act_low, (std::vector<double>{-1, -1}));
    EXPECT_EQ(env.spec().name, "pointmaze-" + std::string(pm::maze_name(id)));
  }
  pm::PointMazeEnv course(pm::CourseOptions{});
  EXPECT_EQ(course.spec().name, "pointmaze-course");
  EXPECT_EQ(course.spec().obs_dim, 4);
  EXPECT_EQ(course.spec().max_steps, 300);
  for (const std::string& name : pm::point_maze_env_names()) {
    auto env = pm::make_point_maze_env(name);
    ASSERT_TRUE(env.has_value()) << name;
    EXPECT_EQ((*env)->spec().name, name);
  }
  const auto bad = pm::make_point_maze_env("pointmaze-huge");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("pointmaze-umaze"), std::string::npos);  // lists the valid names
}

// Goal and start: a candidate centre + U(±0.25) per axis, start centre > 0.5 from the noisy goal.
TEST(PointMazeEnv, ResetDistributionsMatchGymnasiumRobotics) {
  for (pm::MazeId id : {pm::MazeId::umaze, pm::MazeId::open, pm::MazeId::medium, pm::MazeId::large}) {
    pm::PointMazeEnv env(opts(id));
    const pm::MazeMap& m = env.maze();
    const int n = 4000;
    auto d = env.make_data(n);
    env.reset(d, 99);
    std::vector<int> goal_cells(m.rows() * m.cols(), 0);
    double sum[4] = {0, 0, 0, 0}, sq[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i) {
      const pm::Xy g = env.goal(d, i), s{d.qpos[2 * i], d.qpos[2 * i + 1]};
      const pm::Cell gc = m.cell_of(g), sc = m.cell_of(s);
      ASSERT_FALSE(m.is_wall(gc));
      ASSERT_FALSE(m.is_wall(sc));
      const pm::Xy gcen = m.cell_center(gc), scen = m.cell_center(sc);
      const double off[4] = {g.x - gcen.x, g.y - gcen.y, s.x - scen.x, s.y - scen.y};
      for (int k = 0; k < 4; ++k) {
        ASSERT_LE(std::abs(off[k]), 0.25 + 1e-7);
        sum[k] += off[k];
        sq[k] += off[k] * off[k];
      }
      EXPECT_GT(std::hypot(scen.x - g.x, scen.y - g.y), 0.5);
      EXPECT_EQ(d.qvel[2 * i], 0.0);
      EXPECT_EQ(d.qvel[2 * i + 1], 0.0);
      // The observation is the documented flattening of the dict.
      const auto o = env.obs(d, i);
      EXPECT_EQ(o[0], s.x);
      EXPECT_EQ(o[4], s.x);
      EXPECT_EQ(o[5], s.y);
      EXPECT_EQ(o[6], g.x);
      EXPECT_EQ(o[7], g.y);
      EXPECT_EQ(d.elapsed[i], 0);
      goal_cells[gc.row * m.cols() + gc.col] += 1;
    }
    for (int k = 0; k < 4; ++k) {
      const double mean = sum[k] / n, var = sq[k] / n - mean * mean;
      EXPECT_NEAR(mean, 0.0, 0.02) << pm::maze_name(id) << " noise " << k;
      EXPECT_NEAR(var, 0.25 / 12.0, 0.0035) << pm::maze_name(id) << " noise " << k;  // (0.5)²/12
    }
    // The goal index is uniform over the candidates.
    const double expected = static_cast<double>(n) / m.goal_candidates().size();
    for (const pm::Xy c : m.goal_candidates()) {
      const int count = goal_cells[m.cell_of(c).row * m.cols() + m.cell_of(c).col];
      EXPECT_NEAR(count, expected, 5.0 * std::sqrt(expected)) << pm::maze_name(id);
    }
  }
}

TEST(PointMazeEnv, CourseResetIsTheFixedGoalAndTheNoisyStart) {
  pm::PointMazeEnv env(pm::CourseOptions{});
  const int n = 4000;
  auto d = env.make_data(n);
  env.reset(d, 5);
  int row5 = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(env.goal(d, i).x, -2.0);
    EXPECT_EQ(env.goal(d, i).y, 2.0);
    const double x = d.qpos[2 * i], y = d.qpos[2 * i + 1];
    ASSERT_LE(std::abs(x + 0.5), 0.25 + 1e-7);
    ASSERT_LE(std::abs(y + 2.0), 0.25 + 1e-7);
    const pm::Cell c = env.maze().cell_of({x, y});
    ASSERT_TRUE(c == (pm::Cell{5, 3}) || c == (pm::Cell{6, 3}));
    row5 += c.row == 5;
    EXPECT_FALSE(d.success[i]);
    EXPECT_EQ(env.obs(d, i).size(), 4u);
  }
  EXPECT_NEAR(row5, n / 2, 5.0 * std::sqrt(n / 4.0));
}

TEST(PointMazeEnvDeathTest, SetStateChecksSizes) {
  pm::PointMazeEnv env(opts(pm::MazeId::umaze));
  auto d = env.make_data(1);
  env.reset(d, 0);
  const std::vector<double> three = {0, 0, 0}, two = {0, 0};
  EXPECT_DEATH(env.set_state(d, 0, three, two), "qpos and qvel must have 2 values");
  EXPECT_DEATH(env.set_state(d, 0, two, two, three), "aux");
  EXPECT_DEATH(env.set_state(d, 1, two, two), "out of range");
}

// Gymnasium-Robotics' own test map: one goal cell, three reset cells; the reset_cell option.
TEST(PointMazeEnv, CustomMapAndResetCellOption) {
  pm::PointMazeOptions o;
  o.map = {"####", "#rr#", "#rg#", "####"};
  pm::PointMazeEnv env(o);
  EXPECT_EQ(env.spec().name, "pointmaze-custom");
  EXPECT_EQ(env.spec().max_steps, 0);  // no TimeLimit for a custom map unless asked
  auto d = env.make_data(500);
  env.reset(d, 42);
  for (int i = 0; i < d.n_envs; ++i) {
    EXPECT_EQ(env.maze().cell_of(env.goal(d, i)), (pm::Cell{2, 2}));
    const pm::Cell s = env.maze().cell_of({d.qpos[2 * i], d.qpos[2 * i + 1]});
    EXPECT_NE(s, (pm::Cell{2, 2}));
  }
  o.reset_cell = pm::Cell{1, 2};
  pm::PointMazeEnv fixed(o);
  fixed.reset(d, 42);
  for (int i = 0; i < d.n_envs; ++i) {
    EXPECT_EQ(fixed.maze().cell_of({d.qpos[2 * i], d.qpos[2 * i + 1]}), (pm::Cell{1, 2}));
  }
}
