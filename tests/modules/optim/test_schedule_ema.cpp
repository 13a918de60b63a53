#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>
import mimic.core;
import mimic.optim;

namespace {

TEST(Schedule, ConstantAndStep) {
  const auto c = mimic::optim::constant_schedule(3e-4);
  EXPECT_DOUBLE_EQ(c.lr(0), 3e-4);
  EXPECT_DOUBLE_EQ(c.lr(12345), 3e-4);
  const auto s = mimic::optim::step_schedule(1.0, 10, 0.5);
  EXPECT_DOUBLE_EQ(s.lr(9), 1.0);
  EXPECT_DOUBLE_EQ(s.lr(10), 0.5);
  EXPECT_DOUBLE_EQ(s.lr(25), 0.25);
}

TEST(Schedule, WarmupCosineIsTheLambdaLRFormula) {
  const long T = 1000, W = 100;
  const auto s = mimic::optim::warmup_cosine_579(1e-4, T);
  EXPECT_EQ(s.warmup_steps, W);
  EXPECT_EQ(s.lr(0), 0.0);  // the first step runs at lr 0 under warmup
  for (long k : {1L, 50L, 99L}) EXPECT_DOUBLE_EQ(s.factor(k), double(k) / W);
  for (long k : {100L, 101L, 550L, 999L, 1000L, 1500L}) {
    const double want = std::max(0.0, 0.5 * (1 + std::cos(std::numbers::pi * double(k - W) / double(T - W))));
    EXPECT_NEAR(s.factor(k), want, 1e-15) << k;
  }
  EXPECT_DOUBLE_EQ(s.factor(W), 1.0);
  // MS-DP: W = 500; a schedule with W = 0 and T = 0 must not divide by zero.
  const auto z = mimic::optim::warmup_cosine_schedule(1.0, 0, 0);
  EXPECT_TRUE(std::isfinite(z.factor(0)));
}

TEST(Ema, DiffusersDecayRuleAndUpdate) {
  std::vector<float> p = {1.0f, -1.0f};
  mimic::optim::Ema ema(p, {});
  // n = 1 → s = 0 → d = 0 (shadow jumps to p); n = 2 → s = 1 → d = 2/11; then (1+s)/(10+s).
  std::vector<double> shadow = {1.0, -1.0};
  for (int n = 1; n <= 30; ++n) {
    p[0] = float(n);
    p[1] = float(-0.5 * n);
    const int s = n - 1;
    const double want_d = s == 0 ? 0.0 : std::min((1.0 + s) / (10.0 + s), 0.9999);
    const double d = ema.step(p);
    EXPECT_DOUBLE_EQ(d, want_d) << n;
    for (int i = 0; i < 2; ++i) {
      shadow[i] -= (1 - want_d) * (shadow[i] - p[i]);
      EXPECT_NEAR(ema.shadow()[i], shadow[i], 1e-5 * (1 + std::abs(shadow[i])));
    }
  }
  EXPECT_EQ(ema.num_updates(), 30);
  // The cap: d reaches 0.9999 only at s ≥ 89,990.
  mimic::optim::Ema late(p, {});
  late.set_num_updates(89990);
  EXPECT_DOUBLE_EQ(late.next_decay(), 0.9999);
  late.set_num_updates(89989);
  EXPECT_LT(late.next_decay(), 0.9999);
}

TEST(Ema, DpReferenceRuleFirstTwoUpdatesCopy) {
  std::vector<float> p = {2.0f};
  mimic::optim::EmaConfig cfg;
  cfg.rule = mimic::optim::EmaRule::dp_reference;
  mimic::optim::Ema ema(p, cfg);
  double shadow = 2.0;
  for (int n = 0; n < 20; ++n) {
    p[0] = float(3 + n);
    const int s = std::max(0, n - 1);
    const double want = s == 0 ? 0.0 : std::clamp(1 - std::pow(1.0 + s, -0.75), 0.0, 0.9999);
    EXPECT_DOUBLE_EQ(ema.step(p), want) << n;
    shadow = want * shadow + (1 - want) * p[0];
    EXPECT_NEAR(ema.shadow()[0], shadow, 1e-5 * shadow);
  }
  std::vector<float> out(1);
  ema.copy_to(out);
  EXPECT_EQ(out[0], ema.shadow()[0]);
}

TEST(Ema, FixedDecay) {
  std::vector<float> p = {0.0f};
  mimic::optim::EmaConfig cfg;
  cfg.rule = mimic::optim::EmaRule::fixed;
  cfg.fixed_decay = 0.9;
  mimic::optim::Ema ema(p, cfg);
  p[0] = 1.0f;
  double s = 0;
  for (int i = 0; i < 10; ++i) {
    EXPECT_DOUBLE_EQ(ema.step(p), 0.9);
    s = 0.9 * s + 0.1;
  }
  EXPECT_NEAR(ema.shadow()[0], s, 1e-6);
}

}  // namespace
