#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../env_test_util.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.reacher;

namespace rc = mimic::envs::reacher;

namespace {

struct Errors {
  double qpos = 0, qvel = 0, tip = 0, reward_v5 = 0, reward_v4 = 0;
};

// Replays a golden Reacher run through both versions from its initial state and returns the
// largest deviations over all rows (rows > last_row are skipped).
Errors replay(const std::string& file, double tx, double ty, std::vector<double>* q1_out = nullptr,
              std::size_t last_row = 1000) {
  const envtest::Csv csv = envtest::read_csv(std::string(MIMIC_TESTDATA) + "/golden/" + file);
  EXPECT_EQ(csv.rows.size(), 51u) << file;
  rc::ReacherOptions o5, o4;
  o4.version = rc::Version::v4;
  auto v5 = rc::make_reacher(o5);
  auto v4 = rc::make_reacher(o4);
  auto d5 = v5->make_data(1), d4 = v4->make_data(1);
  const std::vector<double> qpos = {csv.at(0, "qpos0"), csv.at(0, "qpos1"), tx, ty};
  const std::vector<double> qvel = {csv.at(0, "qvel0"), csv.at(0, "qvel1"), 0.0, 0.0};
  v5->set_state(d5, 0, qpos, qvel);
  v4->set_state(d4, 0, qpos, qvel);
  Errors e;
  // Row 0 is mj_forward's fresh kinematics.
  e.tip = std::max(std::abs(d5.obs[8] + tx - csv.at(0, "tip_x")), std::abs(d5.obs[9] + ty - csv.at(0, "tip_y")));
  for (std::size_t k = 1; k < csv.rows.size() && k <= last_row; ++k) {
    const std::vector<double> a = {csv.at(k, "a0"), csv.at(k, "a1")};
    v5->step(d5, a);
    v4->step(d4, a);
    e.qpos = std::max({e.qpos, std::abs(d5.qpos[0] - csv.at(k, "qpos0")), std::abs(d5.qpos[1] - csv.at(k, "qpos1"))});
    e.qvel = std::max({e.qvel, std::abs(d5.qvel[0] - csv.at(k, "qvel0")), std::abs(d5.qvel[1] - csv.at(k, "qvel1"))});
    e.tip =
        std::max({e.tip, std::abs(d5.obs[8] + tx - csv.at(k, "tip_x")), std::abs(d5.obs[9] + ty - csv.at(k, "tip_y"))});
    e.reward_v5 = std::max(e.reward_v5, std::abs(d5.reward[0] - csv.at(k, "reward_v5")));
    // v4: -hypot(tip[k-1] - target) - |a_k|^2, from the previous row.
    const double v4_ref =
        -std::hypot(csv.at(k - 1, "tip_x") - tx, csv.at(k - 1, "tip_y") - ty) - (a[0] * a[0] + a[1] * a[1]);
    e.reward_v4 = std::max(e.reward_v4, std::abs(d4.reward[0] - v4_ref));
    if (q1_out) q1_out->push_back(d5.qpos[1]);
    // Both versions share the dynamics.
    EXPECT_EQ(d4.qpos, d5.qpos);
    EXPECT_EQ(d4.qvel, d5.qvel);
  }
  std::printf("%s: max |dqpos| %.3g |dqvel| %.3g |dtip| %.3g |dreward_v5| %.3g |dreward_v4| %.3g\n", file.c_str(),
              e.qpos, e.qvel, e.tip, e.reward_v5, e.reward_v4);
  return e;
}

void expect_within(const Errors& e, double tol) {
  EXPECT_LE(e.qpos, tol);
  EXPECT_LE(e.qvel, tol);
  EXPECT_LE(e.tip, tol);
  EXPECT_LE(e.reward_v5, tol);
  EXPECT_LE(e.reward_v4, tol);
}

}  // namespace

TEST(ReacherGolden, SinusoidRunMatchesMuJoCo) { expect_within(replay("reacher_A_sinusoid.csv", 0.12, -0.08), 1e-8); }

TEST(ReacherGolden, SaturatingRunMatchesMuJoCo) {
  expect_within(replay("reacher_B_saturating.csv", -0.15, 0.11), 1e-8);
}

TEST(ReacherGolden, JointLimitRunBeforeContactMatchesMuJoCo) {
  // Joint1 first passes 3.0 rad during step 9; until then the run is limit-free.
  expect_within(replay("reacher_C_joint_limit.csv", 0.1, 0.1, nullptr, 8), 1e-8);
}

TEST(ReacherGolden, JointLimitRunMatchesMuJoCo222SoftConstraint) {
  // Beyond the qualitative requirement: the soft limit follows MuJoCo 2.2.2's reference
  // acceleration and regulariser, so the whole limit phase matches the golden run too (later
  // MuJoCo versions differ here, docs/environments.md §1.2).
  expect_within(replay("reacher_C_joint_limit.csv", 0.1, 0.1), 1e-8);
}

TEST(ReacherGolden, JointLimitRunBehavesLikeMuJoCo) {
  const envtest::Csv csv = envtest::read_csv(std::string(MIMIC_TESTDATA) + "/golden/reacher_C_joint_limit.csv");
  std::vector<double> q1;
  replay("reacher_C_joint_limit.csv", 0.1, 0.1, &q1);
  double mj_peak = 0.0;
  for (std::size_t k = 1; k < csv.rows.size(); ++k) mj_peak = std::max(mj_peak, csv.at(k, "qpos1"));
  const double peak = *std::max_element(q1.begin(), q1.end());
  const double rest = q1.back(), mj_rest = csv.at(50, "qpos1");
  std::printf("joint-limit run: peak %.5f (MuJoCo %.5f), overshoot %.4f vs %.4f; rest %.5f (MuJoCo %.5f)\n", peak,
              mj_peak, peak - 3.0, mj_peak - 3.0, rest, mj_rest);
  EXPECT_NEAR(peak - 3.0, mj_peak - 3.0, 0.1 * (mj_peak - 3.0));  // overshoot within 10 %
  EXPECT_NEAR(rest, mj_rest, 0.01);
}
