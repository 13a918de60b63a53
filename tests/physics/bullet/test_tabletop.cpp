// The Bullet tabletop scene: the multibody built from the URDF numbers against the kinematics and
// ManiSkill's mass matrix, the implicit drives, contacts, and the state-only determinism.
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

std::array<double, 9> from(const std::vector<double>& v) {
  std::array<double, 9> q{};
  for (int k = 0; k < 9; ++k) q[k] = v[k];
  return q;
}

// `steps` physics steps of the world.
void run(bt::TabletopWorld& w, int steps) {
  for (int k = 0; k < steps; ++k) w.step();
}

// One control step as the envs run it: the state written back (which drops contacts and warm
// starts), then five physics steps.
void control_step(bt::TabletopWorld& w, const bt::CubeId* cube = nullptr) {
  std::array<double, 9> q, v;
  w.robot(q, v);
  w.set_robot(q, v);
  if (cube) w.set_cube(*cube, w.cube(*cube));
  run(w, 5);
}

}  // namespace

// The multibody's link frames (COM frames composed with the inverse inertial frames) coincide
// with the URDF chain: the eigen-decomposed inertial frames are placed correctly.
TEST(Tabletop, BulletLinkFramesMatchKinematics) {
  const auto c = msgolden::load_constants();
  bt::TabletopWorld world;
  for (const char* cfg : {"rest", "zero", "perturbed1", "perturbed2"}) {
    const auto q = from(c.at(std::string(cfg) + ".qpos"));
    const std::array<double, 9> zeros{};
    world.set_robot(q, zeros);
    std::array<bt::Pose, bt::kPandaLinks> bullet, fk;
    world.link_poses(bullet);
    bt::panda_link_poses(q, fk);
    for (int l = 0; l < bt::kPandaLinks; ++l) {
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(bullet[l].p[k], fk[l].p[k] + bt::kPandaBaseWorld[k], 1e-12) << cfg << l;
      const double dot = std::abs(bullet[l].q[0] * fk[l].q[0] + bullet[l].q[1] * fk[l].q[1] +
                                  bullet[l].q[2] * fk[l].q[2] + bullet[l].q[3] * fk[l].q[3]);
      EXPECT_NEAR(dot, 1.0, 1e-12) << cfg << " link " << l;
    }
  }
}

// docs/manipulation.md Part A §11, Part C §2: the joint-space inertia at rest (checklist item 3),
// diag 1.970242, 2.33886, 1.458219, 1.03376, 0.027084, 0.054261, 0.006736 — here the whole 9 x 9 matrix of Pinocchio at
// four configurations against Bullet's articulated-body M(q). The reference model is exported
// from SAPIEN's loaded articulation, which gives the four frame-only links (link8, TCP, pads)
// mass 1e-6 and inertia 1e-6 each: about 6e-6 on the arm's diagonal, hence the 1.2e-5 tolerance.
TEST(Tabletop, MassMatrixMatchesPinocchio) {
  const auto c = msgolden::load_constants();
  bt::TabletopWorld world;
  double worst = 0.0;
  for (const char* cfg : {"rest", "zero", "perturbed1", "perturbed2"}) {
    const auto q = from(c.at(std::string(cfg) + ".qpos"));
    const std::array<double, 9> zeros{};
    world.set_robot(q, zeros);
    std::array<double, 81> m;
    world.mass_matrix(m);
    const auto& ref = c.at(std::string(cfg) + ".mass_matrix_9x9");
    for (int k = 0; k < 81; ++k) {
      EXPECT_NEAR(m[k], ref[k], 1.2e-5) << cfg << " entry " << k;
      worst = std::max(worst, std::abs(m[k] - ref[k]));
    }
  }
  const std::array<double, 7> diag{1.970242, 2.33886, 1.458219, 1.03376, 0.027084, 0.054261, 0.006736};
  world.set_robot(bt::kPandaRest, std::array<double, 9>{});
  std::array<double, 81> m;
  world.mass_matrix(m);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(m[k * 10], diag[k], 1e-5);
  std::printf("Bullet M(q) vs Pinocchio: worst |dM| %.3g\n", worst);
}

// Gravity is off on the robot and the drives hold the current pose: no sag over 250 steps.
TEST(Tabletop, HeldPoseDoesNotSag) {
  bt::TabletopWorld world;
  world.set_robot(bt::kPandaRest, std::array<double, 9>{});
  world.set_drive_targets(bt::kPandaRest);
  run(world, 250);
  std::array<double, 9> q, v;
  world.robot(q, v);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(q[k], bt::kPandaRest[k], 1e-9) << k;
}

// The implicit drive is stable at dt = 0.01 even on the fingers (15 g against d = 100: an
// explicit PD would diverge) and follows PhysX's backward-Euler law: closing from 0.04 towards
// -0.01 reaches the limit 0 in about four control steps (ManiSkill: 0.0204, 0.00846, 0.0012, 0).
TEST(Tabletop, FingerDriveIsImplicitAndClosesLikePhysx) {
  bt::TabletopWorld world;
  world.set_robot(bt::kPandaRest, std::array<double, 9>{});
  auto target = bt::kPandaRest;
  target[7] = target[8] = -0.01;
  world.set_drive_targets(target);
  const double expect[4] = {0.0204, 0.00846, 0.0012, 0.0};
  for (int step = 0; step < 4; ++step) {
    control_step(world);
    std::array<double, 9> q, v;
    world.robot(q, v);
    std::printf("close step %d: fingers %.5f %.5f\n", step + 1, q[7], q[8]);
    EXPECT_NEAR(q[7], expect[step], 2e-3);
    EXPECT_NEAR(q[8], expect[step], 2e-3);
    EXPECT_GE(q[7], -1e-3);
  }
  std::array<double, 9> f;
  world.drive_forces(f);
  // Pressed into the joint limit 0 with the target 1 cm beyond it: the spring's 10 N, not the cap.
  EXPECT_NEAR(f[7], -10.0, 0.5);
}

// A cube placed on the table stays put (no drift, no sinking) and has ManiSkill's mass.
TEST(Tabletop, CubeRestsOnTable) {
  bt::TabletopWorld world;
  const bt::CubeId cube = world.add_cube();
  EXPECT_NEAR(world.cube_mass(cube), 0.064, 1e-12);
  world.set_cube(cube, bt::BodyState{{{0.05, -0.03, 0.02}, {1, 0, 0, 0}}});
  run(world, 200);
  const bt::BodyState s = world.cube(cube);
  EXPECT_NEAR(s.pose.p[0], 0.05, 1e-5);
  EXPECT_NEAR(s.pose.p[1], -0.03, 1e-5);
  EXPECT_NEAR(s.pose.p[2], 0.02, 1e-4);
  EXPECT_NEAR(s.pose.q[0], 1.0, 1e-6);
}

// Closing on a cube held between the pads: both fingers push on it from their own side with the
// spring force of the 1 cm over-travel target (ManiSkill: about 28 N each), not the 100 N cap.
TEST(Tabletop, GraspSqueezesWithTheSpringForce) {
  bt::TabletopWorld world;
  const bt::CubeId cube = world.add_cube();
  // The TCP at the centre of a cube resting on the table (IK from the rest pose), fingers open.
  bt::Pose goal = bt::panda_tcp_pose(std::span<const double>(bt::kPandaRest.data(), 7));
  goal.p[2] = 0.02;
  const bt::IkResult ik = bt::panda_ik_clik(goal, std::span<const double>(bt::kPandaRest.data(), 7));
  ASSERT_TRUE(ik.success);
  auto start = bt::kPandaRest;
  for (int k = 0; k < 7; ++k) start[k] = ik.q[k];
  world.set_robot(start, std::array<double, 9>{});
  world.set_cube(cube, bt::BodyState{{{goal.p[0] + bt::kPandaBaseWorld[0], goal.p[1], 0.02}, {1, 0, 0, 0}}});
  auto target = start;
  target[7] = target[8] = -0.01;
  world.set_drive_targets(target);
  control_step(world, &cube);
  control_step(world, &cube);
  std::array<double, 9> q, v;
  world.robot(q, v);
  const bt::FingerForces f = world.finger_forces(cube);
  std::printf("grasp: fingers %.5f %.5f, F_left (%.2f %.2f %.2f), F_right (%.2f %.2f %.2f)\n", q[7], q[8], f.left[0],
              f.left[1], f.left[2], f.right[0], f.right[1], f.right[2]);
  EXPECT_NEAR(q[7], 0.02, 1.5e-3);
  EXPECT_NEAR(q[8], 0.02, 1.5e-3);
  // Left finger opens along hand +y = world -y at rest: the cube pushes it towards -y.
  EXPECT_LT(f.left[1], -20.0);
  EXPECT_GT(f.right[1], 20.0);
  EXPECT_LT(std::abs(f.left[1]), 40.0);
}

// A step depends on the written state only: a world that has already stepped and a fresh one
// give bitwise the same result from the same state.
TEST(Tabletop, StepsAreAFunctionOfTheWrittenState) {
  bt::TabletopWorld a, b;
  const bt::CubeId ca = a.add_cube(), cb = b.add_cube();
  auto q = bt::kPandaRest;
  q[1] += 0.3;
  a.set_robot(q, std::array<double, 9>{});
  a.set_cube(ca, bt::BodyState{{{0.02, 0.0, 0.02}, {1, 0, 0, 0}}});
  run(a, 37);  // history
  std::array<double, 9> qa, va;
  a.robot(qa, va);
  const bt::BodyState sa = a.cube(ca);
  auto target = bt::kPandaRest;
  target[7] = target[8] = -0.01;
  for (bt::TabletopWorld* w : {&a, &b}) {
    w->set_robot(qa, va);
    w->set_cube(w == &a ? ca : cb, sa);
    w->set_drive_targets(target);
    run(*w, 5);
  }
  std::array<double, 9> q1, v1, q2, v2;
  a.robot(q1, v1);
  b.robot(q2, v2);
  for (int k = 0; k < 9; ++k) {
    EXPECT_EQ(q1[k], q2[k]) << k;
    EXPECT_EQ(v1[k], v2[k]) << k;
  }
  EXPECT_EQ(a.cube(ca).pose.p, b.cube(cb).pose.p);
}

// Joint limits hold a drive pushing beyond them: every joint driven to 5 rad (m) past each end,
// one at a time, from the rest pose. PhysX stops joint 1 at 2.8971 (golden beyond_limit).
TEST(Tabletop, JointLimitsHoldADriveBeyondThem) {
  for (int j = 0; j < 9; ++j) {
    for (const double dir : {-1.0, 1.0}) {
      bt::TabletopWorld world;
      world.set_robot(bt::kPandaRest, std::array<double, 9>{});
      auto target = bt::kPandaRest;
      target[j] = (dir > 0 ? bt::kPandaUpper[j] : bt::kPandaLower[j]) + dir * 5.0;
      world.set_drive_targets(target);
      double worst = 0.0;
      for (int t = 0; t < 100; ++t) {
        world.step();
        std::array<double, 9> q, v;
        world.robot(q, v);
        worst = std::max(worst, dir > 0 ? q[j] - bt::kPandaUpper[j] : bt::kPandaLower[j] - q[j]);
      }
      std::printf("joint %d %s: worst overshoot %.4g\n", j, dir > 0 ? "upper" : "lower", worst);
      EXPECT_LT(worst, 0.05) << "joint " << j << (dir > 0 ? " upper" : " lower");
    }
  }
}
