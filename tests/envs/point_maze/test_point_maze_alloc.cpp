// No allocation in the step loop once the Box2D worlds exist. Box2D allocates with malloc (not
// operator new), so this binary interposes glibc's malloc family to count every allocation.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <vector>

#include "../malloc_counter.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.point_maze;

namespace pm = mimic::envs::point_maze;

TEST(PointMazeAlloc, StepAllocatesNothingAfterWarmUp) {
  for (pm::MazeId id : {pm::MazeId::umaze, pm::MazeId::large}) {
    pm::PointMazeOptions o;
    o.maze = id;
    o.reset_target = true;  // goal redraws inside step as well
    pm::PointMazeEnv env(o);
    auto d = env.make_data(16);
    d.auto_reset = true;
    env.reset(d, 1);
    mimic::core::Rng rng(2);
    std::vector<double> a(32);
    auto run = [&](int steps) {
      for (int t = 0; t < steps; ++t) {
        for (double& v : a) v = 3.0 * rng.uniform() - 1.5;
        env.step(d, a);
      }
    };
    run(2000);  // builds the worlds and Box2D's contact pools
    g_allocations = 0;
    g_counting = true;
    run(2000);  // includes auto-resets (300-step caps) and wall contacts
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << pm::maze_name(id);
  }
  // The counter works: a vector allocates.
  g_counting = true;
  std::vector<double>* v = new std::vector<double>(100);
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 2);
  delete v;
}
