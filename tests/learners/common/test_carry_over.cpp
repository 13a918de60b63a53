// RolloutOptions::expert_carry_over: the course's never-reset WaypointController across
// demonstration episodes (docs/environments.md §5.4, §6 item 17; docs/algorithms.md §10 item 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "learner_fixture.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.point_maze;
import mimic.learners.common;

namespace L = mimic::learners;
namespace pm = mimic::envs::point_maze;

// With a stateless expert carry-over changes nothing but the bookkeeping: one expert slot, one
// begin_episode, every visited state labelled once, and episode k keeps the batched run's start.
TEST(CarryOver, StatelessExpertGivesTheBatchedPathsThroughOneSlot) {
  fake::Point env(20);
  fake::PointExpert expert;
  auto o = fixture::demo_options(5, 20, 11);
  o.expert_seed = 3;
  const auto batched = L::rollout(env, nullptr, &expert, o);
  o.expert_carry_over = true;
  const auto carried = L::rollout(env, nullptr, &expert, o);
  ASSERT_EQ(carried.size(), 5u);
  ASSERT_EQ(expert.begins.size(), 1u);
  EXPECT_EQ(expert.begins[0], 1);
  int steps = 0;
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(carried[k].obs, batched[k].obs);
    EXPECT_EQ(carried[k].actions, batched[k].actions);
    steps += carried[k].length;
  }
  EXPECT_EQ(expert.calls[0], steps);
  o.fresh_labels = true;
  EXPECT_DEATH(L::rollout(env, nullptr, &expert, o), "exclude each other");
}

// The course controller: the first episode is the reset controller's, and once it has reached the
// goal every later label is clip(10·((−2, 2) − pos) − vel), straight at the goal through the walls.
TEST(CarryOver, CourseControllerPointsAtTheGoalAfterTheFirstEpisode) {
  const auto env = pm::make_point_maze_course();
  const auto expert = pm::make_course_expert();
  auto o = fixture::demo_options(4, 300, 21);
  o.expert_seed = 22;
  const auto reset = L::rollout(*env, nullptr, expert.get(), o);
  o.expert_carry_over = true;
  const auto carried = L::rollout(*env, nullptr, expert.get(), o);
  const auto again = L::rollout(*env, nullptr, expert.get(), o);
  ASSERT_TRUE(reset[0].success);
  EXPECT_EQ(carried[0].obs, reset[0].obs);
  EXPECT_EQ(carried[0].actions, reset[0].actions);
  for (int k = 1; k < 4; ++k) {
    const auto& p = carried[k];
    EXPECT_EQ(std::vector<double>(p.obs.begin(), p.obs.begin() + 4),
              std::vector<double>(reset[k].obs.begin(), reset[k].obs.begin() + 4));  // same start
    EXPECT_NE(p.actions, reset[k].actions);
    for (int t = 0; t < p.length; ++t) {
      const double* ob = p.obs.data() + 4 * t;
      EXPECT_EQ(p.actions[2 * t], std::clamp(10.0 * (-2.0 - ob[0]) - ob[2], -1.0, 1.0))
          << "episode " << k << " step " << t;
      EXPECT_EQ(p.actions[2 * t + 1], std::clamp(10.0 * (2.0 - ob[1]) - ob[3], -1.0, 1.0))
          << "episode " << k << " step " << t;
    }
    EXPECT_EQ(p.obs, again[k].obs);  // deterministic
  }
}

TEST(CarryOver, ConfigKeyValidatesAndExcludesFreshStates) {
  auto c = L::make_algo_config("bc", {});
  EXPECT_FALSE(c.boolean("expert_carry_over"));  // default: the controller resets per episode
  ASSERT_TRUE(c.set("expert_carry_over", "true"));
  EXPECT_TRUE(L::validate_config(c));
  ASSERT_TRUE(c.set("demo_expert_reset", "state"));
  const auto r = L::validate_config(c);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().describe().find("expert_carry_over"), std::string::npos);
}
