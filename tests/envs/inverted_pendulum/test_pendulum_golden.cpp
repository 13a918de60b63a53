#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../env_test_util.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.inverted_pendulum;

namespace ip = mimic::envs::inverted_pendulum;

namespace {

// Replays a golden pendulum run (actions from the file, or the feedback law) through v5 and v4.
double replay(const std::string& file, bool feedback) {
  const envtest::Csv csv = envtest::read_csv(std::string(MIMIC_TESTDATA) + "/golden/" + file);
  EXPECT_GT(csv.rows.size(), 2u);
  auto v5 = ip::make_inverted_pendulum(200, ip::Version::v5);
  auto v4 = ip::make_inverted_pendulum(200, ip::Version::v4);
  auto d5 = v5->make_data(1), d4 = v4->make_data(1);
  const std::vector<double> qpos = {csv.at(0, "x"), csv.at(0, "theta")};
  const std::vector<double> qvel = {csv.at(0, "xdot"), csv.at(0, "thetadot")};
  v5->set_state(d5, 0, qpos, qvel);
  v4->set_state(d4, 0, qpos, qvel);
  double worst = 0.0;
  for (std::size_t k = 1; k < csv.rows.size(); ++k) {
    double a = csv.at(k, "action");
    if (feedback) {  // 0.3 x + 3 theta + 0.2 x' + 0.5 theta' of the pre-step observation
      const double* o = d5.obs.data();
      EXPECT_NEAR(a, 0.3 * o[0] + 3 * o[1] + 0.2 * o[2] + 0.5 * o[3], 1e-9);
      a = 0.3 * o[0] + 3 * o[1] + 0.2 * o[2] + 0.5 * o[3];
    }
    v5->step(d5, std::vector<double>{a});
    v4->step(d4, std::vector<double>{a});
    const double ref[4] = {csv.at(k, "x"), csv.at(k, "theta"), csv.at(k, "xdot"), csv.at(k, "thetadot")};
    for (int j = 0; j < 4; ++j) worst = std::max(worst, std::abs(d5.obs[j] - ref[j]));
    const bool terminated = csv.at(k, "terminated") != 0.0;
    EXPECT_EQ(d5.terminated[0] != 0, terminated) << file << " row " << k;
    EXPECT_EQ(d4.terminated[0] != 0, terminated);
    EXPECT_EQ(d5.reward[0], terminated ? 0.0 : 1.0);  // v5: 0 on the terminating step
    EXPECT_EQ(d4.reward[0], 1.0);                     // v4: +1 always
    EXPECT_EQ(d4.obs, d5.obs);
  }
  const bool survived = csv.rows.size() == 201 && csv.rows.back()[csv.col("terminated")] == 0.0;
  EXPECT_EQ(d5.truncated[0] != 0, survived);
  EXPECT_EQ(d5.success[0] != 0, survived);
  std::printf("%s: %zu steps, max |d(x, theta, x', theta')| = %.3g\n", file.c_str(), csv.rows.size() - 1, worst);
  return worst;
}

}  // namespace

TEST(PendulumGolden, ZeroActionRun) { EXPECT_LE(replay("pendulum_zero.csv", false), 1e-8); }
TEST(PendulumGolden, ConstantActionRun) { EXPECT_LE(replay("pendulum_const05.csv", false), 1e-8); }
TEST(PendulumGolden, SaturatingSineRun) { EXPECT_LE(replay("pendulum_sine.csv", false), 1e-8); }
TEST(PendulumGolden, FeedbackRunSurvives200Steps) { EXPECT_LE(replay("pendulum_feedback.csv", true), 1e-8); }

TEST(PendulumGolden, SliderLimitBehavesLikeMuJoCo) {
  // docs/environments.md §3.4: a = +3 from rest: x first exceeds 1 at step 8, peaks at 1.07007 m and rests
  // at 1.00201 m; the hinge rests at -1.57319 rad against its 90 degree limit.
  auto env = ip::make_inverted_pendulum(1000, ip::Version::v4);
  auto d = env->make_data(1);
  env->set_state(d, 0, std::vector<double>{0.0, 0.0}, std::vector<double>{0.0, 0.0});
  double peak = 0.0;
  int first = -1;
  for (int t = 1; t <= 400; ++t) {
    env->step(d, std::vector<double>{3.0});
    peak = std::max(peak, d.qpos[0]);
    if (first < 0 && d.qpos[0] > 1.0) first = t;
  }
  std::printf("slider limit: first > 1 at step %d, peak %.5f, rest x %.5f, theta %.5f\n", first, peak, d.qpos[0],
              d.qpos[1]);
  EXPECT_EQ(first, 8);
  EXPECT_NEAR(peak - 1.0, 0.07007, 0.1 * 0.07007);
  EXPECT_NEAR(d.qpos[0], 1.00201, 0.005);
  EXPECT_NEAR(d.qpos[1], -1.57319, 0.01);
}
