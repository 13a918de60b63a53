#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <utility>
#include <vector>
import mimic.core;
import mimic.physics.box2d;

namespace b2 = mimic::physics::box2d;

namespace {

constexpr double kDensity = 133.33333333333334, kDamping = 0.23873241463784298;

b2::CircleDef ball_at(double x, double y) {
  b2::CircleDef c;
  c.position = {x, y};
  c.radius = 0.1;
  c.density = kDensity;
  c.linear_damping = kDamping;
  c.category = 0x0002;
  c.mask = 0x0001;
  return c;
}

// A solid square of half-size h centred at the origin, counter-clockwise (collides on its outside).
std::vector<b2::Vec2> square(double h) { return {{-h, -h}, {h, -h}, {h, h}, {-h, h}}; }
// A square room of half-size h, clockwise: its inside is the free side.
std::vector<b2::Vec2> room(double h) { return {{-h, -h}, {-h, h}, {h, h}, {h, -h}}; }

bool bitwise_equal(const b2::BodyState& a, const b2::BodyState& b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

}  // namespace

TEST(Box2dWorld, CircleMassIsDensityTimesArea) {
  b2::World w;
  const b2::BodyId id = w.add_circle(ball_at(0, 0));
  EXPECT_NEAR(w.mass(id), 4.1887902047863914, 1e-6);  // MuJoCo's sphere mass, in float32
}

// Box2D 2.4's v = (v + h F/m) / (1 + h c) is MuJoCo's implicit-damping Euler; only float32 rounding differs.
TEST(Box2dWorld, FreeFlightIsImplicitDampingEuler) {
  b2::World w;
  const b2::BodyId id = w.add_circle(ball_at(0, 0));
  double x = 0.0, v = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double a = std::sin(0.07 * k);
    w.apply_force(id, {100.0 * a, 0.0});
    w.step();
    v = (v + 0.01 * 100.0 * a / 4.1887902047863914) / (1.0 + 0.01 * kDamping);
    x += 0.01 * v;
    const b2::BodyState s = w.state(id);
    ASSERT_NEAR(s.velocity.x, v, 1e-5) << "step " << k;
    ASSERT_NEAR(s.position.x, x, 1e-5) << "step " << k;
    ASSERT_EQ(s.position.y, 0.0);
  }
}

TEST(Box2dWorld, ForceActsForOneStepOnly) {
  b2::World w;
  const b2::BodyId id = w.add_circle(ball_at(0, 0));
  w.apply_force(id, {100.0, 0.0});
  w.step();
  const double v1 = w.state(id).velocity.x;
  w.step();
  EXPECT_NEAR(w.state(id).velocity.x, v1 / (1.0 + 0.01 * kDamping), 1e-6);
}

TEST(Box2dWorld, ClampVelocityIsPerAxis) {
  b2::World w;
  const b2::BodyId id = w.add_circle(ball_at(0, 0));
  w.set_state(id, {{0, 0}, {7.0, -9.0}});
  w.clamp_velocity(id, 5.0);
  EXPECT_EQ(w.state(id).velocity.x, 5.0);
  EXPECT_EQ(w.state(id).velocity.y, -5.0);
  w.set_state(id, {{0, 0}, {3.0, -2.0}});
  w.clamp_velocity(id, 5.0);
  EXPECT_EQ(w.state(id).velocity.x, 3.0);
}

TEST(Box2dWorld, StatesAreFloat32) {
  EXPECT_EQ(b2::engine_round(0.5), 0.5);
  EXPECT_NE(b2::engine_round(0.1), 0.1);
  EXPECT_EQ(b2::engine_round(0.1), static_cast<double>(0.1f));
  b2::World w;
  const b2::BodyId id = w.add_circle(ball_at(0, 0));
  w.set_state(id, {{0.1, -0.6}, {0.3, 0.0}});
  EXPECT_EQ(w.state(id).position.x, b2::engine_round(0.1));
  EXPECT_EQ(w.state(id).position.y, b2::engine_round(-0.6));
}

TEST(Box2dWorld, HandlesGoStaleWhenTheBodyIsRemoved) {
  b2::World w;
  const b2::BodyId a = w.add_circle(ball_at(0, 0));
  EXPECT_TRUE(w.contains(a));
  w.remove_body(a);
  EXPECT_FALSE(w.contains(a));
  const b2::BodyId b = w.add_circle(ball_at(1, 0));  // reuses the slot with a new generation
  EXPECT_EQ(b.index, a.index);
  EXPECT_NE(b.generation, a.generation);
  EXPECT_TRUE(w.contains(b));
  EXPECT_FALSE(w.contains(a));
  EXPECT_FALSE(w.contains(b2::BodyId{}));
}

TEST(Box2dWorldDeathTest, StaleHandleIsACheckedMisuse) {
  b2::World w;
  const b2::BodyId a = w.add_circle(ball_at(0, 0));
  w.remove_body(a);
  EXPECT_DEATH((void)w.state(a), "stale or foreign BodyId");
  EXPECT_DEATH(w.add_static_loop(std::vector<b2::Vec2>{{0, 0}, {1, 0}}), "at least 3 vertices");
}

// Against a chain edge Box2D rests at total radius (0.1 + 0.01 skin) minus linearSlop (0.005).
TEST(Box2dWorld, BallRestsAgainstALoopAtTheSkinDistance) {
  b2::World w;
  w.add_static_loop(square(1.0), {.friction = 0.0, .restitution = 0.0, .category = 0x0001, .mask = 0x0002});
  const b2::BodyId id = w.add_circle(ball_at(1.5, 0.3));
  for (int k = 0; k < 200; ++k) {
    w.apply_force(id, {-100.0, 0.0});
    w.step();
    ASSERT_GT(w.state(id).position.x, 1.0 + 0.1 - 0.01) << "step " << k;
  }
  EXPECT_NEAR(w.state(id).position.x, 1.0 + 0.105, 2e-4);
  EXPECT_NEAR(w.state(id).position.y, 0.3, 1e-6);  // frictionless, normal along x
  EXPECT_EQ(w.touching_contacts(id), 1);
}

TEST(Box2dWorld, FilteredShapesDoNotCollide) {
  b2::World w;
  w.add_static_loop(square(1.0), {.friction = 0.0, .restitution = 0.0, .category = 0x0001, .mask = 0x0004});
  const b2::BodyId id = w.add_circle(ball_at(1.5, 0.0));
  for (int k = 0; k < 100; ++k) {
    w.apply_force(id, {-100.0, 0.0});
    w.step();
  }
  EXPECT_LT(w.state(id).position.x, 0.9);
  EXPECT_EQ(w.touching_contacts(id), 0);
}

namespace {

// Runs a ball with 500 steps of contact history and a fresh one from the same state, stepping
// both with the same forces; returns the first step at which they differ (−1: never) and the
// number of touching contacts seen.
std::pair<int, int> history_vs_fresh(bool warm_starting) {
  const b2::SurfaceDef wall{.friction = 0.0, .restitution = 0.0, .category = 0x0001, .mask = 0x0002};
  b2::WorldDef def;
  def.warm_starting = warm_starting;
  b2::World used(def);
  used.add_static_loop(room(1.0), wall);
  used.add_static_loop(square(0.3), wall);  // a pillar in the middle: convex corners too
  const b2::BodyId a = used.add_circle(ball_at(0.6, 0.6));
  mimic::core::Rng rng(7);
  for (int k = 0; k < 500; ++k) {  // bounce around the square's corner and faces
    used.apply_force(a, {100.0 * (2 * rng.uniform() - 1) - 40.0, 100.0 * (2 * rng.uniform() - 1) - 40.0});
    used.step();
  }
  b2::World fresh(def);
  fresh.add_static_loop(room(1.0), wall);
  fresh.add_static_loop(square(0.3), wall);
  const b2::BodyId b = fresh.add_circle(ball_at(-0.6, 0.6));
  // Continue from the used world's own current state (pressed into the room's corner).
  const b2::BodyState start = used.state(a);
  used.set_state(a, start);
  fresh.set_state(b, start);
  int touching = 0, first_diff = -1;
  for (int k = 0; k < 300 && first_diff < 0; ++k) {
    const b2::Vec2 f{100.0 * (2 * rng.uniform() - 1) - 40.0, 100.0 * (2 * rng.uniform() - 1) - 40.0};
    used.apply_force(a, f);
    fresh.apply_force(b, f);
    used.step();
    fresh.step();
    if (!bitwise_equal(used.state(a), fresh.state(b))) first_diff = k;
    touching += used.touching_contacts(a);
  }
  return {first_diff, touching};
}

}  // namespace

// With warm starting off, a step depends only on the written state: a world with a long contact
// history and a fresh one continue bitwise identically from the same (position, velocity).
TEST(Box2dWorld, StepIsAFunctionOfTheWrittenState) {
  const auto [first_diff, touching] = history_vs_fresh(false);
  EXPECT_EQ(first_diff, -1);
  EXPECT_GT(touching, 50);  // the comparison did exercise contacts
}

// The same experiment with Box2D's default warm starting shows the hidden state it would carry.
TEST(Box2dWorld, WarmStartingWouldCarryHiddenContactState) { EXPECT_GE(history_vs_fresh(true).first, 0); }
