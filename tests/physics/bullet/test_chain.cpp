#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "models.h"
import mimic.core;
import mimic.physics.bullet;

namespace bt = mimic::physics::bullet;

namespace {

bt::ChainDesc reacher_chain() {
  bt::ChainDesc d;
  d.gravity = {0.0, 0.0, -9.81};
  bt::Body link{
      testmodels::kLinkMass, {0.05, 0.0, 0.0}, {testmodels::kLinkIxx, testmodels::kLinkIzz, testmodels::kLinkIzz}};
  bt::Body tip{testmodels::kTipMass, {0.11, 0.0, 0.0}, {testmodels::kTipI, testmodels::kTipI, testmodels::kTipI}};
  d.links.push_back({bt::JointType::revolute, {0, 0, 1}, {0, 0, 0.01}, link});
  d.links.push_back({bt::JointType::revolute, {0, 0, 1}, {0.1, 0, 0}, bt::combine(link, tip)});
  return d;
}

bt::ChainDesc pendulum_chain() {
  bt::ChainDesc d;
  d.gravity = {0.0, 0.0, -9.81};
  d.links.push_back(
      {bt::JointType::prismatic,
       {1, 0, 0},
       {0, 0, 0},
       {10.471975511965979, {0, 0, 0}, {0.048171087355043531, 0.12671090369478843, 0.12671090369478843}}});
  d.links.push_back(
      {bt::JointType::revolute,
       {0, 1, 0},
       {0, 0, 0},
       {5.0185916413633063, {0.0005, 0, 0.3}, {0.18874976687308845, 0.18874976687308845, 0.0059070042064090326}}});
  return d;
}

}  // namespace

TEST(Combine, MergesMassComAndParallelAxisInertia) {
  const bt::Body link{
      testmodels::kLinkMass, {0.05, 0, 0}, {testmodels::kLinkIxx, testmodels::kLinkIzz, testmodels::kLinkIzz}};
  const bt::Body tip{testmodels::kTipMass, {0.11, 0, 0}, {testmodels::kTipI, testmodels::kTipI, testmodels::kTipI}};
  const bt::Body b = bt::combine(link, tip);
  EXPECT_NEAR(b.mass, 0.039793506945470715, 1e-17);              // m2 of docs/environments.md §2.2
  EXPECT_NEAR(b.mass * b.com[0], 0.0022410027595607192, 1e-17);  // s2
  EXPECT_NEAR(b.inertia[2] + b.mass * b.com[0] * b.com[0], 1.7903936532808232e-4, 1e-17);  // I2 about joint1
}

TEST(Chain, ReacherMassMatrixAndBiasMatchClosedForm) {
  bt::Chain chain(reacher_chain());
  ASSERT_EQ(chain.dofs(), 2);
  mimic::core::Rng rng(7);
  double worst_m = 0.0, worst_c = 0.0, worst_rel = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const double q[2] = {rng.uniform(-7, 7), rng.uniform(-3.2, 3.2)};
    const double big = trial % 2 ? 200.0 : 20.0;
    const double v[2] = {rng.uniform(-big, big), rng.uniform(-big, big)};
    chain.set_state(q, v);
    double m[4], c[2], mr[4], cr[2];
    chain.mass_and_bias(m, c);
    testmodels::reacher_closed_form(q[1], v[0], v[1], mr, cr);
    m[0] += 1.0;  // armature: Bullet has none, the env adds it to diag(M)
    m[3] += 1.0;
    for (int k = 0; k < 4; ++k) worst_m = std::max(worst_m, std::abs(m[k] - mr[k]));
    for (int k = 0; k < 2; ++k) {
      if (big < 100) worst_c = std::max(worst_c, std::abs(c[k] - cr[k]));
      worst_rel = std::max(worst_rel, std::abs(c[k] - cr[k]) / std::max(1.0, std::abs(cr[k])));
    }
  }
  EXPECT_LE(worst_m, 1e-12);
  EXPECT_LE(worst_c, 1e-12);
  EXPECT_LE(worst_rel, 1e-12);  // at joint speeds up to 200 rad/s: no damping, no velocity cap
}

TEST(Chain, PendulumMassMatrixAndBiasMatchClosedForm) {
  bt::Chain chain(pendulum_chain());
  mimic::core::Rng rng(8);
  double worst_m = 0.0, worst_c = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const double q[2] = {rng.uniform(-1.1, 1.1), rng.uniform(-1.6, 1.6)};
    const double v[2] = {rng.uniform(-10, 10), rng.uniform(-20, 20)};
    chain.set_state(q, v);
    double m[4], c[2], mr[4], cr[2];
    chain.mass_and_bias(m, c);
    testmodels::pendulum_closed_form(q[1], v[1], mr, cr);
    for (int k = 0; k < 4; ++k) worst_m = std::max(worst_m, std::abs(m[k] - mr[k]));
    for (int k = 0; k < 2; ++k) worst_c = std::max(worst_c, std::abs(c[k] - cr[k]));
  }
  EXPECT_LE(worst_m, 1e-12);
  EXPECT_LE(worst_c, 1e-12);
}

TEST(Chain, InverseMassTimesMassIsIdentity) {
  bt::Chain chain(pendulum_chain());
  const double q[2] = {0.3, 0.4}, v[2] = {0.1, -0.2};
  chain.set_state(q, v);
  double inv[4], a0[2], m[4], c[2];
  chain.inverse_mass_and_free_acceleration(inv, a0);
  chain.mass_and_bias(m, c);
  for (int r = 0; r < 2; ++r)
    for (int col = 0; col < 2; ++col)
      EXPECT_NEAR(m[r * 2] * inv[col] + m[r * 2 + 1] * inv[2 + col], r == col ? 1.0 : 0.0, 1e-13);
  // a0 is the zero-torque acceleration: M a0 + c = 0.
  for (int r = 0; r < 2; ++r) EXPECT_NEAR(m[r * 2] * a0[0] + m[r * 2 + 1] * a0[1] + c[r], 0.0, 1e-12);
}

TEST(Chain, FingertipForwardKinematics) {
  bt::Chain chain(reacher_chain());
  mimic::core::Rng rng(9);
  for (int trial = 0; trial < 100; ++trial) {
    const double q[2] = {rng.uniform(-7, 7), rng.uniform(-3, 3)};
    chain.set_positions(q);
    const auto p = chain.point_world(1, {0.11, 0.0, 0.0});
    EXPECT_NEAR(p[0], 0.1 * std::cos(q[0]) + 0.11 * std::cos(q[0] + q[1]), 1e-15);
    EXPECT_NEAR(p[1], 0.1 * std::sin(q[0]) + 0.11 * std::sin(q[0] + q[1]), 1e-15);
    EXPECT_NEAR(p[2], 0.01, 1e-15);
  }
}

TEST(Chain, PendulumTipsTowardPlusXForPositiveTheta) {
  bt::Chain chain(pendulum_chain());
  const double q[2] = {0.25, 0.1};
  chain.set_positions(q);
  const auto top = chain.point_world(1, {0.0, 0.0, 0.6});
  EXPECT_NEAR(top[0], 0.25 + 0.6 * std::sin(0.1), 1e-15);
  EXPECT_NEAR(top[2], 0.6 * std::cos(0.1), 1e-15);
}
