#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include "learner_fixture.h"
import mimic.core;
import mimic.optim;
import mimic.policies;
import mimic.learners.common;

using namespace mimic;
namespace L = mimic::learners;

TEST(Rollout, ExpertDemonstrationsAndSeededResets) {
  fake::Point env(20);
  fake::PointExpert expert;
  auto o = fixture::demo_options(4, 20, 5);
  auto a = L::rollout(env, nullptr, &expert, o);
  auto b = L::rollout(env, nullptr, &expert, o);
  ASSERT_EQ(a.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a[k].length, 20);
    EXPECT_EQ(a[k].obs, b[k].obs);
    EXPECT_TRUE(a[k].labels.empty());
    EXPECT_TRUE(a[k].success);  // the expert reaches the target within 20 steps from [-1, 1]^2
    EXPECT_EQ(expert.begins[k], 1);
  }
  // Episode k's start depends on its own stream only: 2 episodes reproduce the first 2 of 4.
  o.episodes = 2;
  auto c = L::rollout(env, nullptr, &expert, o);
  EXPECT_EQ(c[1].obs, a[1].obs);
}

TEST(Rollout, LabelsEveryVisitedStateOnceAndStopsAtTermination) {
  fake::Point env(50, /*terminate_radius=*/0.2);
  fake::PointExpert expert;
  auto policy = fixture::point_policy(policies::PolicyKind::gaussian, 1);
  auto o = fixture::demo_options(3, 50, 9);
  o.policy_seed = 4;
  o.label = true;
  auto paths = L::rollout(env, policy.get(), &expert, o);
  for (int k = 0; k < 3; ++k) {
    const auto& p = paths[k];
    ASSERT_EQ(p.labels.size(), p.actions.size());
    EXPECT_EQ(expert.calls[k], p.length);  // once per visited state
    EXPECT_EQ(expert.begins[k], 1);
    for (int t = 0; t < p.length; ++t) {
      for (int d = 0; d < 2; ++d) {
        EXPECT_DOUBLE_EQ(p.labels[t * 2 + d], std::clamp(-4.0 * p.obs[t * 2 + d], -1.0, 1.0));
      }
    }
    if (p.length < 50) EXPECT_TRUE(p.terminated);
  }
  // β = 1 executes the expert everywhere while the labels stay the expert's.
  o.beta = 1.0;
  auto mixed = L::rollout(env, policy.get(), &expert, o);
  for (const auto& p : mixed) EXPECT_EQ(p.actions, p.labels);
}

TEST(Evaluate, SummaryLinesUsePythonFormatting) {
  auto r = L::summarize({-1.5, -2.0, -0.25}, {1, 0, 1}, {50, 50, 50});
  EXPECT_EQ(L::summary_lines(r),
            "Success rate:  0.6666666666666666\nAverage reward (success only):  -0.875\n"
            "Average reward (all):  -1.25\n");
  EXPECT_EQ(L::episode_lines(r).substr(0, 34), "test 0, success True, reward -1.5\n");
  auto none = L::summarize({1.0}, {0}, {3});
  EXPECT_EQ(none.avg_reward_success, 0.0);
  EXPECT_NE(L::eval_json(r, 7).find("\"wilson_low\""), std::string::npos);
}

// BC with the Trainer learns the proportional expert, and evaluation is a function of the seeds.
TEST(Trainer, BcOnDemonstrationsSolvesTheFakeTaskDeterministically) {
  fake::Point env(30);
  fake::PointExpert expert;
  auto demos = L::rollout(env, nullptr, &expert, fixture::demo_options(20, 30, 1));
  auto data = L::stack_paths(demos, 2, 2);
  EXPECT_EQ(data.size(), 600);
  auto run = [&]() {
    auto policy = fixture::point_policy(policies::PolicyKind::mlp, 3);
    L::Trainer trainer(*policy, optim::adam(1e-3));
    core::Rng order(2);
    double first = 0, last = 0;
    for (int e = 0; e < 60; ++e) {
      auto loss = trainer.epoch(data, 32, order);
      EXPECT_TRUE(loss);
      EXPECT_EQ(loss->batches, 600 / 32);
      if (e == 0) first = loss->sum / loss->batches;
      last = loss->sum / loss->batches;
    }
    EXPECT_LT(last, first * 0.2);
    EXPECT_EQ(trainer.steps(), 60 * (600 / 32));
    L::EvalProtocol p{50, 30, true, L::SuccessRule::final_state, 77, 78};
    return L::evaluate(env, *policy, p);
  };
  auto r1 = run();
  auto r2 = run();
  EXPECT_GE(r1.success_rate, 0.9);
  EXPECT_EQ(r1.returns, r2.returns);
}

TEST(Trainer, NanLossStopsWithANumericErrorBeforeStepping) {
  auto policy = fixture::point_policy(policies::PolicyKind::gaussian, 3);
  L::Trainer trainer(*policy, optim::adam(1e-3));
  std::vector<float> obs = {std::nanf(""), 0.0f}, act = {0.0f, 0.0f};
  const auto before = policy->params().hash();
  auto r = trainer.step(obs, act, 1);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::numeric);
  EXPECT_EQ(policy->params().hash(), before);
  EXPECT_EQ(trainer.steps(), 0);
}
