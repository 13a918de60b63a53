#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../common/fake_env.h"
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

// On the fake point task (reward −distance) the policy gradient improves the mean return.
TEST(Reinforce, ImprovesTheMeanReturnAndLogsEveryTenIterations) {
  fake::Point env(20);
  policies::PolicySpec s;
  s.kind = policies::PolicyKind::gaussian;
  s.obs_dim = 2;
  s.act_dim = 2;
  s.hidden_dim = 32;
  s.gaussian.clamp_log_std = false;
  s.gaussian.std_eps = 0.0f;
  auto p = std::move(policies::make_policy(s).value());
  policies::PolicySpec bs = s;
  bs.kind = policies::PolicyKind::mlp;
  bs.act_dim = 1;
  auto b = std::move(policies::make_policy(bs).value());
  core::Rng r1(1), r2(2);
  p->init(r1);
  b->init(r2);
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
  std::rewind(out);
  std::string text;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, out)) text.append(buf, n);
  std::fclose(out);
  EXPECT_EQ(text.substr(0, 12), "Episode: 0, ");
  EXPECT_NE(text.find("Episode: 50, reward: "), std::string::npos);
  EXPECT_NE(text.find(", max path length: 20\n"), std::string::npos);
  EXPECT_EQ(text.find("Episode: 5,"), std::string::npos);
}
