// The MuJoCo 2.2.2 reference runs of tests/testdata/golden replayed on the Box2D port.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../env_test_util.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.point_maze;

namespace pm = mimic::envs::point_maze;

namespace {

struct FreeRunErrors {
  double pos = 0.0;  // max |x − x_ref| / max(1, |x_ref|)
  double vel = 0.0;  // max |v − v_ref|
};

// Replays a point.xml run (no walls) from its row 0 with its recorded actions.
FreeRunErrors replay_free(const std::string& file) {
  const envtest::Csv csv = envtest::read_csv(envtest::golden(file));
  EXPECT_EQ(csv.rows.size(), 201u) << file;
  if (csv.rows.size() < 2) return {1e9, 1e9};
  pm::PointMazeOptions o;
  o.maze = pm::MazeId::open;
  o.max_steps = 1000;
  o.walls = false;  // point.xml alone
  pm::PointMazeEnv env(o);
  auto d = env.make_data(1);
  env.reset(d, 0);
  const std::vector<double> q0 = {csv.at(0, "x"), csv.at(0, "y")}, v0 = {csv.at(0, "vx"), csv.at(0, "vy")};
  env.set_state(d, 0, q0, v0);
  FreeRunErrors err;
  for (std::size_t k = 1; k < csv.rows.size(); ++k) {
    const std::vector<double> a = {csv.at(k, "a0"), csv.at(k, "a1")};
    env.step(d, a);
    const double ref[4] = {csv.at(k, "x"), csv.at(k, "y"), csv.at(k, "vx"), csv.at(k, "vy")};
    for (int c = 0; c < 2; ++c) {
      const double e = std::abs(d.qpos[c] - ref[c]) / std::max(1.0, std::abs(ref[c]));
      err.pos = std::max(err.pos, e);
      EXPECT_LE(e, 2e-5) << file << " step " << k << " qpos[" << c << "]";
      const double ev = std::abs(d.qvel[c] - ref[2 + c]);
      err.vel = std::max(err.vel, ev);
      EXPECT_LE(ev, 2e-5) << file << " step " << k << " qvel[" << c << "]";
    }
  }
  std::printf("%s: max position error %.3g (relative to max(1,|x|)), max velocity error %.3g\n", file.c_str(), err.pos,
              err.vel);
  return err;
}

}  // namespace

TEST(PointMazeGolden, FreeConstantActionMatchesMuJoCo) {
  const FreeRunErrors e = replay_free("point_free_const.csv");
  EXPECT_LE(e.pos, 2e-5);
  EXPECT_LE(e.vel, 2e-5);
}

TEST(PointMazeGolden, FreeVaryingActionWithClipsMatchesMuJoCo) {
  const FreeRunErrors e = replay_free("point_free_varying.csv");
  EXPECT_LE(e.pos, 2e-5);
  EXPECT_LE(e.vel, 2e-5);
}

TEST(PointMazeGolden, CourseControllerRunMatchesMuJoCo) {
  const envtest::Csv csv = envtest::read_csv(envtest::golden("pointmaze_medium_expert.csv"));
  ASSERT_EQ(csv.rows.size(), 217u);
  pm::PointMazeEnv env(pm::CourseOptions{});
  auto d = env.make_data(1);
  env.reset(d, 0);
  const std::vector<double> q0 = {csv.at(0, "x"), csv.at(0, "y")}, v0 = {0.0, 0.0};
  env.set_state(d, 0, q0, v0);
  pm::CourseExpertOptions o;
  o.waypoint.fixed_u = 0.5;  // the golden run replaced every np.random.uniform() by 0.5
  pm::CourseExpert expert(o);
  expert.prepare(1, 0);
  expert.begin_episode(0, env.obs(d, 0));
  double max_pos = 0.0, max_vel = 0.0, max_act = 0.0;
  int terminated_at = -1;
  for (std::size_t k = 1; k < csv.rows.size() && terminated_at < 0; ++k) {
    std::vector<double> a(2);
    const std::vector<double> obs(env.obs(d, 0).begin(), env.obs(d, 0).end());
    expert.act(0, obs, a);
    // Targets are exact arithmetic on cell centres: they must agree to the last bit's neighbourhood.
    EXPECT_NEAR(expert.target(0).x, csv.at(k, "target_x"), 1e-12) << "step " << k;
    EXPECT_NEAR(expert.target(0).y, csv.at(k, "target_y"), 1e-12) << "step " << k;
    max_act = std::max({max_act, std::abs(a[0] - csv.at(k, "a0")), std::abs(a[1] - csv.at(k, "a1"))});
    env.step(d, a);
    for (int c = 0; c < 2; ++c) {
      const double ref = csv.at(k, c == 0 ? "x" : "y"), vref = csv.at(k, c == 0 ? "vx" : "vy");
      max_pos = std::max(max_pos, std::abs(d.qpos[c] - ref) / std::max(1.0, std::abs(ref)));
      max_vel = std::max(max_vel, std::abs(d.qvel[c] - vref));
    }
    EXPECT_EQ(d.reward[0], csv.at(k, "reward")) << "step " << k;
    EXPECT_EQ(d.terminated[0] != 0, csv.at(k, "terminated") != 0.0) << "step " << k;
    if (d.terminated[0]) terminated_at = static_cast<int>(k);
  }
  std::printf("course controller run: max position error %.3g, velocity %.3g, action %.3g; terminated at %d\n", max_pos,
              max_vel, max_act, terminated_at);
  EXPECT_EQ(terminated_at, 216);
  EXPECT_LE(max_pos, 1e-4);
  EXPECT_LE(max_vel, 1e-3);
  EXPECT_TRUE(d.success[0]);
}

namespace {

struct WallRun {
  double rest_x = 0.0;
  double min_x = 0.0;
  double max_abs_dy = 0.0;
};

WallRun replay_wall(const std::string& file) {
  const envtest::Csv csv = envtest::read_csv(envtest::golden(file));
  EXPECT_GT(csv.rows.size(), 10u) << file;
  pm::PointMazeOptions o;
  o.maze = pm::MazeId::umaze;
  o.max_steps = 1000;
  pm::PointMazeEnv env(o);
  auto d = env.make_data(1);
  env.reset(d, 0);
  const std::vector<double> q0 = {csv.at(0, "x"), csv.at(0, "y")}, v0 = {0.0, 0.0};
  env.set_state(d, 0, q0, v0);
  WallRun r{0.0, 1e9, 0.0};
  for (std::size_t k = 1; k < csv.rows.size(); ++k) {
    const std::vector<double> a = {csv.at(k, "a0"), csv.at(k, "a1")};
    env.step(d, a);
    r.min_x = std::min(r.min_x, d.qpos[0]);
    r.max_abs_dy = std::max(r.max_abs_dy, std::abs(d.qpos[1] - q0[1]));
  }
  r.rest_x = d.qpos[0];
  std::printf("%s: rest x %.9f (MuJoCo %.9f), deepest %.6f\n", file.c_str(), r.rest_x, csv.rows.back()[csv.col("x")],
              r.min_x);
  return r;
}

}  // namespace

// MuJoCo's soft contact rests at x = −1.398502 against the wall face at −1.5; Box2D with the
// 0.0035 m skin correction should rest within 5 mm, never pass the face and keep y untouched.
TEST(PointMazeGolden, WallPushRestsWhereMuJoCoRests) {
  const WallRun r = replay_wall("pointmaze_umaze_wall_push.csv");
  EXPECT_NEAR(r.rest_x, -1.3985020369, 5e-3);
  EXPECT_GT(r.min_x, -1.5 + pm::kBallRadius - 0.01);  // at most 1 cm of overlap, no tunnelling
  EXPECT_EQ(r.max_abs_dy, 0.0);
}

TEST(PointMazeGolden, WallImpactAtFullSpeedDoesNotTunnel) {
  const WallRun r = replay_wall("pointmaze_umaze_wall_impact.csv");
  EXPECT_NEAR(r.rest_x, -1.3985020369, 5e-3);
  EXPECT_GT(r.min_x, -1.5 + pm::kBallRadius - 0.03);  // MuJoCo itself goes 2.2 cm past touching
  EXPECT_EQ(r.max_abs_dy, 0.0);
}
