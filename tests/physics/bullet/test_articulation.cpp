#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "models.h"
import mimic.core;
import mimic.physics.bullet;

namespace bt = mimic::physics::bullet;

namespace {

bt::ArticulationDesc reacher_articulation() {
  bt::ArticulationDesc d;
  bt::Body link{
      testmodels::kLinkMass, {0.05, 0.0, 0.0}, {testmodels::kLinkIxx, testmodels::kLinkIzz, testmodels::kLinkIzz}};
  bt::Body tip{testmodels::kTipMass, {0.11, 0.0, 0.0}, {testmodels::kTipI, testmodels::kTipI, testmodels::kTipI}};
  d.chain.links.push_back({bt::JointType::revolute, {0, 0, 1}, {0, 0, 0.01}, link});
  d.chain.links.push_back({bt::JointType::revolute, {0, 0, 1}, {0.1, 0, 0}, bt::combine(link, tip)});
  bt::DofParams j0{1.0, 1.0, 200.0, -1.0, 1.0, false, 0.0, 0.0};
  bt::DofParams j1{1.0, 1.0, 200.0, -1.0, 1.0, true, -3.0, 3.0};
  d.dofs = {j0, j1};
  d.timestep = 0.01;
  d.substeps = 2;
  return d;
}

// Closed-form Reacher acceleration (docs/environments.md §2.2).
void closed_acc(const double q[2], const double v[2], const double u[2], double a[2]) {
  double m[4], c[2];
  testmodels::reacher_closed_form(q[1], v[0], v[1], m, c);
  const double t0 = 200.0 * std::clamp(u[0], -1.0, 1.0) - v[0] - c[0];
  const double t1 = 200.0 * std::clamp(u[1], -1.0, 1.0) - v[1] - c[1];
  const double det = m[0] * m[3] - m[1] * m[2];
  a[0] = (m[3] * t0 - m[1] * t1) / det;
  a[1] = (m[0] * t1 - m[2] * t0) / det;
}

}  // namespace

TEST(Articulation, RungeKuttaMatchesClosedFormIntegration) {
  bt::Articulation art(reacher_articulation());
  double q[2] = {0.05, -0.07}, v[2] = {0.003, -0.002};
  double qr[2] = {q[0], q[1]}, vr[2] = {v[0], v[1]};
  double worst = 0.0;
  for (int t = 0; t < 50; ++t) {
    const double u[2] = {0.8 * std::sin(0.3 * t), -0.6 * std::cos(0.2 * t)};
    art.step(q, v, u);
    for (int sub = 0; sub < 2; ++sub) {  // textbook RK4 on the closed form
      const double h = 0.01;
      double k1[2], k2[2], k3[2], k4[2], qs[2], vs[2];
      closed_acc(qr, vr, u, k1);
      for (int i = 0; i < 2; ++i) {
        qs[i] = qr[i] + 0.5 * h * vr[i];
        vs[i] = vr[i] + 0.5 * h * k1[i];
      }
      double v2[2] = {vs[0], vs[1]};
      closed_acc(qs, vs, u, k2);
      for (int i = 0; i < 2; ++i) {
        qs[i] = qr[i] + 0.5 * h * v2[i];
        vs[i] = vr[i] + 0.5 * h * k2[i];
      }
      double v3[2] = {vs[0], vs[1]};
      closed_acc(qs, vs, u, k3);
      for (int i = 0; i < 2; ++i) {
        qs[i] = qr[i] + h * v3[i];
        vs[i] = vr[i] + h * k3[i];
      }
      double v4[2] = {vs[0], vs[1]};
      closed_acc(qs, vs, u, k4);
      for (int i = 0; i < 2; ++i) {
        qr[i] += h * (vr[i] + 2 * v2[i] + 2 * v3[i] + v4[i]) / 6.0;
        vr[i] += h * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) / 6.0;
      }
    }
    for (int i = 0; i < 2; ++i) worst = std::max({worst, std::abs(q[i] - qr[i]), std::abs(v[i] - vr[i])});
  }
  EXPECT_LE(worst, 1e-11);
}

TEST(Articulation, SoftLimitHoldsJointNearItsRange) {
  bt::Articulation art(reacher_articulation());
  double q[2] = {0.0, 2.9}, v[2] = {0.0, 0.0};
  const double u[2] = {0.0, 1.0};  // 200 N m into the +3 rad limit
  double peak = 0.0;
  for (int t = 0; t < 100; ++t) {
    art.step(q, v, u);
    peak = std::max(peak, q[1]);
  }
  EXPECT_GT(peak, 3.0);
  EXPECT_LT(peak, 3.5);
  EXPECT_NEAR(q[1], 3.004, 0.01);  // MuJoCo rests at 3.00400 under this load
  EXPECT_NEAR(v[1], 0.0, 1e-3);
}

TEST(Articulation, StepLeavesChainAtLastStageConfiguration) {
  bt::Articulation art(reacher_articulation());
  double q[2] = {0.1, 0.2}, v[2] = {1.0, -2.0};
  const double u[2] = {0.3, 0.4};
  art.step(q, v, u);
  const auto stale = art.chain().point_world(1, {0.11, 0, 0});
  const double fk_x = 0.1 * std::cos(q[0]) + 0.11 * std::cos(q[0] + q[1]);
  EXPECT_GT(std::abs(stale[0] - fk_x), 1e-9);  // stale kinematics differ from FK(final q)
  EXPECT_LT(std::abs(stale[0] - fk_x), 1e-3);
}
