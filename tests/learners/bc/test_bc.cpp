#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../common/learner_fixture.h"
import mimic.core;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.bc;

using namespace mimic;
namespace L = mimic::learners;

namespace {
L::Transitions demos(int episodes) {
  fake::Point env(30);
  fake::PointExpert expert;
  return L::stack_paths(L::rollout(env, nullptr, &expert, fixture::demo_options(episodes, 30, 3)), 2, 2);
}
std::unique_ptr<policies::Policy> gaussian() { return fixture::point_policy(policies::PolicyKind::gaussian, 1); }
}  // namespace

TEST(Bc, EpochLoopPrintsTheHandoutLinesAndDropsThePartialBatch) {
  auto data = demos(5);  // 150 samples: 150 // 32 = 4 full batches per epoch
  auto p = gaussian();
  L::bc::BcOptions o;
  o.num_epochs = 12;
  o.batch_size = 32;
  o.lr = 1e-3;
  std::FILE* out = std::tmpfile();
  core::Rng order(2);
  int hooks = 0;
  auto r = L::bc::train_bc(*p, data, o, order, out, [&](int epoch, std::int64_t step, double) {
    EXPECT_EQ(step, (epoch + 1) * 4);
    ++hooks;
    return core::Expected<void>();
  });
  ASSERT_TRUE(r);
  EXPECT_EQ(hooks, 12);
  EXPECT_EQ(r->steps, 48);
  EXPECT_LT(r->epoch_losses.back(), r->epoch_losses.front());
  const std::string text = fixture::read_all(out);
  std::fclose(out);
  EXPECT_EQ(text.substr(0, 10), "[0] loss: ");
  EXPECT_NE(text.find("\n[11] loss: "), std::string::npos);
  // '%.8f' of the epoch's mean batch loss.
  char want[64];
  std::snprintf(want, sizeof want, "[0] loss: %.8f\n", r->epoch_losses[0]);
  EXPECT_EQ(text.substr(0, std::string(want).size()), want);
}

TEST(Bc, Log571DividesTheRunningLossByTenEveryFiftyEpochs) {
  auto data = demos(5);
  auto p = gaussian();
  L::bc::BcOptions o;
  o.num_epochs = 101;
  o.log_every = 50;
  o.log_divisor = 10;
  std::FILE* out = std::tmpfile();
  core::Rng order(2);
  auto r = L::bc::train_bc(*p, data, o, order, out);
  ASSERT_TRUE(r);
  const std::string text = fixture::read_all(out);
  std::fclose(out);
  char want[64];
  std::snprintf(want, sizeof want, "[0] loss: %.8f\n", r->epoch_losses[0] * 4 / 10);
  EXPECT_EQ(text.substr(0, std::string(want).size()), want);
  EXPECT_NE(text.find("[50] loss"), std::string::npos);
  EXPECT_NE(text.find("[100] loss"), std::string::npos);
  EXPECT_EQ(text.find("[1] loss"), std::string::npos);
}

TEST(Bc, SameSeedSameWeightsAndIterationMode) {
  auto data = demos(4);
  auto run = [&](std::uint64_t seed) {
    auto p = gaussian();
    L::bc::BcOptions o;
    o.num_epochs = 5;
    core::Rng order(seed);
    EXPECT_TRUE(L::bc::train_bc(*p, data, o, order, nullptr));
    return p->params().hash();
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
  auto p = gaussian();
  L::bc::BcOptions o;
  o.num_iters = 25;
  o.log_every = 10;
  core::Rng order(1);
  auto r = L::bc::train_bc(*p, data, o, order, nullptr);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->steps, 25);
  EXPECT_EQ(r->epoch_losses.size(), 3u);
}

TEST(Bc, TooFewSamplesIsAnError) {
  auto data = demos(1);  // 30 samples
  auto p = gaussian();
  L::bc::BcOptions o;
  o.batch_size = 64;
  core::Rng order(1);
  auto r = L::bc::train_bc(*p, data, o, order, nullptr);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().describe().find("fewer than batch_size 64"), std::string::npos);
}
