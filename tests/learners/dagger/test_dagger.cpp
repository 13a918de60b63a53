#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../common/learner_fixture.h"
import mimic.core;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.dagger;

using namespace mimic;
namespace L = mimic::learners;
namespace D = mimic::learners::dagger;

TEST(Dagger, BetaSchedules) {
  D::DaggerOptions o;
  EXPECT_EQ(D::beta_at(o, 0), 0.0);
  o.beta_schedule = D::BetaSchedule::linear;
  EXPECT_EQ(D::beta_at(o, 0), 1.0);
  EXPECT_DOUBLE_EQ(D::beta_at(o, 5), 10.0 / 15.0);
  EXPECT_EQ(D::beta_at(o, 20), 0.0);
  o.beta_schedule = D::BetaSchedule::exponential;
  EXPECT_DOUBLE_EQ(D::beta_at(o, 3), 0.125);
  EXPECT_FALSE(D::parse_beta_schedule("cosine"));
}

TEST(Dagger, AggregatesRelabelledRolloutsAndPrintsTheHandoutLines) {
  fake::Point env(20);
  fake::PointExpert expert;
  auto data = L::stack_paths(L::rollout(env, nullptr, &expert, fixture::demo_options(2, 20, 1)), 2, 2);
  ASSERT_EQ(data.size(), 40);
  auto p = fixture::point_policy(policies::PolicyKind::gaussian, 1);
  D::DaggerOptions o;
  o.num_dagger_iters = 4;
  o.epochs_per_iter = 3;
  o.num_trajs_per_dagger = 5;
  o.batch_size = 16;
  o.episode_length = 20;
  o.lr = 1e-3;
  std::FILE* out = std::tmpfile();
  core::Rng order(3);
  std::vector<int> sizes;
  auto r = D::train_dagger(*p, data, env, expert, o, order, out, [&](int, std::int64_t, double, double) {
    sizes.push_back(data.size());
    return core::Expected<void>();
  });
  ASSERT_TRUE(r) << r.error().describe();
  // Every round adds 5 paths x 20 steps (the fake env never terminates), each label the expert's.
  EXPECT_EQ(sizes, (std::vector<int>{140, 240, 340, 440}));
  EXPECT_EQ(r->final_size, 440);
  for (int i = 40; i < data.size(); ++i) {
    for (int d = 0; d < 2; ++d) {
      EXPECT_FLOAT_EQ(data.actions[i * 2 + d], static_cast<float>(std::clamp(-4.0 * data.obs[i * 2 + d], -1.0, 1.0)));
    }
  }
  for (int k = 0; k < 5; ++k) EXPECT_EQ(expert.calls[k], 20);  // last round: once per visited state
  const std::string text = fixture::read_all(out);
  std::fclose(out);
  // 40 // 16 = 2 batches in round 0: "[1,     2] loss: ..."
  EXPECT_EQ(text.substr(0, 17), "[1,     2] loss: ");
  int lines = 0;
  for (std::size_t pos = 0; (pos = text.find("Average DAgger return is ", pos)) != std::string::npos; ++pos) ++lines;
  EXPECT_EQ(lines, 4);
}
