#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../common/learner_fixture.h"
import mimic.core;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.reinforce;

using namespace mimic;
namespace R = mimic::learners::reinforce;

TEST(Reinforce, ReturnsToGoAndPopulationStdNormalisation) {
  std::vector<double> r = {1, 1, 1};
  const auto g = R::returns_to_go(r, 0.5);
  EXPECT_EQ(g, (std::vector<double>{1.75, 1.5, 1.0}));
  std::vector<double> v = {1, 2, 3, 4};
  R::normalize(v);
  const double sd = std::sqrt(1.25);  // ddof 0
  EXPECT_NEAR(v[0], -1.5 / (sd + 1e-9), 1e-12);
  EXPECT_NEAR(v[3], 1.5 / (sd + 1e-9), 1e-12);
}

// The 571 skeleton's hint `return - return.mean()/(return.std() + EPS)` (division first) shifts the
// returns by mean/std and leaves their scale; 'none' leaves them as they are.
TEST(Reinforce, SkeletonAndNoReturnScaling) {
  const double sd = std::sqrt(1.25);  // population std of {1, 2, 3, 4}
  std::vector<double> v = {1, 2, 3, 4};
  R::normalize(v, R::ReturnNormalization::skeleton);
  EXPECT_NEAR(v[0], 1 - 2.5 / (sd + 1e-9), 1e-12);
  EXPECT_NEAR(v[3], 4 - 2.5 / (sd + 1e-9), 1e-12);
  std::vector<double> w = {1, 2, 3, 4};
  R::normalize(w, R::ReturnNormalization::none);
  EXPECT_EQ(w, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(R::parse_return_normalization("skeleton").value(), R::ReturnNormalization::skeleton);
  const auto bad = R::parse_return_normalization("standard");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().describe().find("batch, skeleton, none"), std::string::npos);
}

// On the fake point task (reward −distance) the policy gradient improves the mean return.
TEST(Reinforce, ImprovesTheMeanReturnAndLogsEveryTenIterations) {
  fake::Point env(20);
  auto [p, b] = fixture::rl_pair(2, 2, 32, 1, 2);
  R::ReinforceOptions o;
  o.num_iters = 60;
  o.num_trajs = 20;
  o.episode_length = 20;
  o.lr = 3e-3;
  o.seed = 5;
  core::Rng order(4);
  std::FILE* out = std::tmpfile();
  auto res = R::train_reinforce(*p, *b, env, o, order, out);
  ASSERT_TRUE(res) << res.error().describe();
  double first = 0, last = 0;
  for (int i = 0; i < 10; ++i) first += res->mean_returns[i] / 10;
  for (int i = 50; i < 60; ++i) last += res->mean_returns[i] / 10;
  EXPECT_GT(last, first);
  const std::string text = fixture::read_all(out);
  std::fclose(out);
  EXPECT_EQ(text.substr(0, 12), "Episode: 0, ");
  EXPECT_NE(text.find("Episode: 50, reward: "), std::string::npos);
  EXPECT_NE(text.find(", max path length: 20\n"), std::string::npos);
  EXPECT_EQ(text.find("Episode: 5,"), std::string::npos);
}
