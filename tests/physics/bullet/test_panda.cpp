// The Panda's kinematics against ManiSkill 3.0.1 (constants.txt: SAPIEN's simulated link poses and
// Pinocchio's TCP Jacobian) and against finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "../../maniskill_golden.h"
import mimic.physics.bullet;

namespace bt = mimic::physics::bullet;

namespace {

const std::vector<std::string> kConfigs{"rest", "zero", "perturbed1", "perturbed2"};

std::array<double, 9> qpos_of(const std::map<std::string, std::vector<double>>& c, const std::string& cfg) {
  std::array<double, 9> q{};
  const auto& v = c.at(cfg + ".qpos");
  for (int k = 0; k < 9; ++k) q[k] = v[k];
  return q;
}

// Angle of the rotation taking a to b (both unit quaternions).
double quat_angle(const bt::Quat& a, const bt::Quat& b) {
  const double d = std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  return 2.0 * std::acos(std::min(1.0, d));
}

}  // namespace

// Every link's world pose equals SAPIEN's after robot.set_qpos, sign of the quaternion included
// (the float32 simulator values carry ~1e-7 of rounding).
TEST(PandaKinematics, LinkPosesMatchSapien) {
  const auto c = msgolden::load_constants();
  for (const std::string& cfg : kConfigs) {
    const auto q = qpos_of(c, cfg);
    std::array<bt::Pose, bt::kPandaLinks> poses;
    bt::panda_link_poses(q, poses);
    for (int l = 0; l < bt::kPandaLinks; ++l) {
      const std::string name(bt::panda_link_name(static_cast<bt::PandaLink>(l)));
      const auto& ref = c.at(cfg + ".sim_world_pose." + name);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(poses[l].p[k] + bt::kPandaBaseWorld[k], ref[k], 5e-7) << cfg << " " << name << " p" << k;
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(poses[l].q[k], ref[3 + k], 1e-6) << cfg << " " << name << " q" << k;
    }
  }
}

// docs/manipulation.md Part A §4, §11 (checklist item 1): rest TCP (0.000013, 0, 0.169782 | 0, 1, 0, 0); q = 0 TCP
// (-0.527, 0, 0.8226 | 0, 0.92388, 0.38268, 0), in world coordinates.
TEST(PandaKinematics, TcpValidationValues) {
  const bt::Pose rest = bt::panda_tcp_pose(std::span<const double>(bt::kPandaRest.data(), 7));
  EXPECT_NEAR(rest.p[0] + bt::kPandaBaseWorld[0], 0.000013, 5e-7);
  EXPECT_NEAR(rest.p[1], 0.0, 1e-12);
  EXPECT_NEAR(rest.p[2], 0.169782, 5e-7);
  const bt::Quat down{0.0, 1.0, 0.0, 0.0};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(rest.q[k], down[k], 1e-9);
  const std::array<double, 7> zero{};
  const bt::Pose z = bt::panda_tcp_pose(zero);
  EXPECT_NEAR(z.p[0] + bt::kPandaBaseWorld[0], -0.527, 1e-12);
  EXPECT_NEAR(z.p[1], 0.0, 1e-12);
  EXPECT_NEAR(z.p[2], 0.8226, 1e-12);
  const bt::Quat zq{0.0, 0.9238795325112867, 0.3826834323650898, 0.0};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(z.q[k], zq[k], 1e-12);
}

// The TCP Jacobian equals Pinocchio's (constants.txt) and the central differences of the FK.
TEST(PandaKinematics, TcpJacobianMatchesPinocchioAndFiniteDifferences) {
  const auto c = msgolden::load_constants();
  for (const std::string& cfg : kConfigs) {
    const auto q = qpos_of(c, cfg);
    std::array<double, 42> j;
    bt::panda_tcp_jacobian(std::span<const double>(q.data(), 7), j);
    const auto& ref = c.at(cfg + ".tcp_jacobian_6x7");
    for (int k = 0; k < 42; ++k) EXPECT_NEAR(j[k], ref[k], 2e-6) << cfg << " entry " << k;
    const double h = 1e-6;
    for (int col = 0; col < 7; ++col) {
      std::array<double, 7> qp{}, qm{};
      for (int k = 0; k < 7; ++k) qp[k] = qm[k] = q[k];
      qp[col] += h;
      qm[col] -= h;
      const bt::Pose a = bt::panda_tcp_pose(qp), b = bt::panda_tcp_pose(qm);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR((a.p[r] - b.p[r]) / (2 * h), j[r * 7 + col], 1e-8) << cfg << col;
      // Angular velocity: the rotation vector of a * b^-1 (world axes) over 2h.
      const auto w = bt::se3_log(bt::Pose{{0, 0, 0}, bt::quat_multiply(a.q, bt::quat_conjugate(b.q))});
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(w[3 + r] / (2 * h), j[(3 + r) * 7 + col], 1e-8) << cfg << col;
    }
  }
}

// log6/exp6 are inverses and Jlog6 is the derivative of log6 under a right perturbation, the
// identity the CLIK step relies on.
TEST(PandaKinematics, Se3LogExpAndJlogAgainstFiniteDifferences) {
  const std::vector<std::array<double, 6>> twists{
      {0.1, -0.2, 0.05, 0.3, -0.1, 0.2}, {0.0, 0.0, 0.17, 0.0, 0.0, 0.0}, {-0.3, 0.2, 0.1, 1.2, 0.4, -0.9}};
  for (const auto& t : twists) {
    const bt::Pose m = bt::se3_exp(t);
    const auto back = bt::se3_log(m);
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(back[k], t[k], 1e-12);
    const auto jl = bt::se3_jlog(m);
    const double h = 1e-6;
    for (int col = 0; col < 6; ++col) {
      std::array<double, 6> d{};
      d[col] = h;
      const auto lp = bt::se3_log(bt::compose(m, bt::se3_exp(d)));
      d[col] = -h;
      const auto lm = bt::se3_log(bt::compose(m, bt::se3_exp(d)));
      for (int r = 0; r < 6; ++r) EXPECT_NEAR((lp[r] - lm[r]) / (2 * h), jl[r * 6 + col], 1e-7) << r << "," << col;
    }
  }
}

// Golden: every pd_ee_delta_pos / pd_ee_delta_pose step of ManiSkill's runs solved IK from the
// previous measured qpos for the recorded target pose (root frame); mimic's CLIK must return the
// same joint targets. Both sides start from the same float32 inputs, so the only difference is
// the float32 rounding of the recorded solution (and Pinocchio's own double round-off).
TEST(PandaIk, ClikReproducesManiSkillDriveTargets) {
  const std::vector<std::string> runs{
      "pushcube/pd_ee_delta_pos/plus_x.csv",     "pushcube/pd_ee_delta_pos/plus_y.csv",
      "pushcube/pd_ee_delta_pos/minus_z.csv",    "pushcube/pd_ee_delta_pos/push.csv",
      "pickcube/pd_ee_delta_pos/grasp_lift.csv", "pushcube/pd_ee_delta_pose/rot_axes.csv",
      "pushcube/pd_ee_delta_pose/mixed.csv"};
  double worst = 0.0;
  int solved = 0, failed = 0;
  for (const std::string& file : runs) {
    const msgolden::Run run = msgolden::load_run(file);
    for (int row = 1; row <= run.steps(); ++row) {
      const auto q0 = run.vec(row - 1, "qpos", 9);
      const bt::Pose target{{run.at(row, "ee_target_px"), run.at(row, "ee_target_py"), run.at(row, "ee_target_pz")},
                            {run.at(row, "ee_target_qw"), run.at(row, "ee_target_qx"), run.at(row, "ee_target_qy"),
                             run.at(row, "ee_target_qz")}};
      const bt::IkResult ik = bt::panda_ik_clik(target, std::span<const double>(q0.data(), 7));
      const auto expect = run.vec(row, "drive_target", 7);
      // ManiSkill holds the current qpos when IK fails (the drive target is then q0): mimic's
      // CLIK must fail on exactly those steps.
      bool held = true;
      for (int k = 0; k < 7; ++k) held = held && expect[k] == q0[k];  // the same float32 printed twice
      if (!ik.success) {
        EXPECT_TRUE(held) << file << " row " << row << " error " << ik.error;
        ++failed;
        continue;
      }
      for (int k = 0; k < 7; ++k) {
        EXPECT_NEAR(ik.q[k], expect[k], 2e-6) << file << " row " << row << " joint " << k;
        worst = std::max(worst, std::abs(ik.q[k] - expect[k]));
      }
      ++solved;
    }
  }
  EXPECT_GT(solved, 100);
  std::printf(
      "CLIK vs ManiSkill drive targets: %d solves, worst |dq| %.3g rad; %d failures, all where ManiSkill's failed\n",
      solved, worst, failed);
}

// The single Levenberg-Marquardt step (ManiSkill's GPU IK) moves the TCP along the requested
// small delta to first order.
TEST(PandaIk, LevenbergMarquardtStepFollowsSmallDelta) {
  const std::array<double, 6> delta{0.002, -0.001, 0.0015, 0.0, 0.0, 0.0};
  const auto q = bt::panda_ik_lm_step(std::span<const double>(bt::kPandaRest.data(), 7), delta);
  const bt::Pose before = bt::panda_tcp_pose(std::span<const double>(bt::kPandaRest.data(), 7));
  const bt::Pose after = bt::panda_tcp_pose(q);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(after.p[k] - before.p[k], delta[k], 2e-5);
  EXPECT_LT(quat_angle(before.q, after.q), 1e-4);
}
