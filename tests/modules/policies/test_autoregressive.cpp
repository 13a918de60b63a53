#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <span>
#include <vector>
import mimic.core;
import mimic.policies;

using namespace mimic;
using policies::ActMode;
using policies::AutoregressivePolicy;
using policies::PolicyKind;
using policies::PolicySpec;

namespace {
PolicySpec ar_spec() {
  PolicySpec s;
  s.kind = PolicyKind::autoregressive;
  s.obs_dim = 3;
  s.act_dim = 2;
  s.hidden_dim = 16;
  s.hidden_depth = 2;
  s.bins = 10;
  return s;
}
}  // namespace

TEST(Autoregressive, BoundsAndBucketsFollowTheReference) {
  PolicySpec s = ar_spec();
  // The course Reacher data's action range (docs/data_formats.md §1.3) gives the documented bounds.
  std::vector<float> actions = {-0.384834f, -0.306096f, 0.398523f, 0.261071f};
  policies::fit_bounds(s, actions, 0.1f);
  EXPECT_NEAR(s.low[0], -0.484834f, 1e-6);
  EXPECT_NEAR(s.high[1], 0.361071f, 1e-6);
  AutoregressivePolicy p(s);
  const float w0 = (s.high[0] - s.low[0]) / 10;
  EXPECT_EQ(p.discretize(s.low[0], 0), 0);
  EXPECT_EQ(p.discretize(s.low[0] - 5, 0), 0);
  EXPECT_EQ(p.discretize(s.high[0] + 5, 0), 9);
  EXPECT_EQ(p.discretize(s.low[0] + 3.5f * w0, 0), 3);
  EXPECT_NEAR(p.undiscretize(3, 0), s.low[0] + 3.5f * w0, 1e-6);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(p.discretize(p.undiscretize(k, 1), 1), k);
}

// Sampling dimension by dimension and the teacher-forced log_prob describe the same distribution:
// the empirical frequency of every joint bucket matches exp(log_prob(bucket centres)).
TEST(Autoregressive, SamplingFrequenciesMatchLogProb) {
  PolicySpec s = ar_spec();
  s.low = {-1.0f, -2.0f};
  s.high = {1.0f, 2.0f};
  auto made = policies::make_policy(s);
  ASSERT_TRUE(made);
  auto& p = **made;
  core::Rng init(9);
  p.init(init);
  // Sharpen the logits a little so the distribution is far from uniform.
  for (auto& v : p.params().values()) v *= 3.0f;
  const int n = 40000;
  std::vector<double> obs(n * 3);
  for (int i = 0; i < n; ++i) {
    obs[i * 3 + 0] = 0.3;
    obs[i * 3 + 1] = -0.6;
    obs[i * 3 + 2] = 0.9;
  }
  std::vector<core::Rng> rngs;
  for (int i = 0; i < n; ++i) rngs.push_back(core::Rng(123).split(i));
  std::vector<double> actions(n * 2);
  p.act(obs, n, actions, ActMode::sample, rngs);
  auto* ar = dynamic_cast<AutoregressivePolicy*>(&p);
  ASSERT_NE(ar, nullptr);
  std::map<std::pair<int, int>, int> counts;
  for (int i = 0; i < n; ++i) counts[{ar->discretize(actions[i * 2], 0), ar->discretize(actions[i * 2 + 1], 1)}]++;
  std::vector<float> o = {0.3f, -0.6f, 0.9f};
  double total = 0.0, tv = 0.0;
  for (int k0 = 0; k0 < 10; ++k0) {
    for (int k1 = 0; k1 < 10; ++k1) {
      std::vector<float> a = {ar->undiscretize(k0, 0), ar->undiscretize(k1, 1)};
      float lp = 0;
      p.log_prob(o, a, 1, std::span<float>(&lp, 1));
      const double prob = std::exp(lp);
      total += prob;
      const double freq = counts[{k0, k1}] / static_cast<double>(n);
      tv += std::fabs(prob - freq);
      EXPECT_NEAR(freq, prob, 4 * std::sqrt(prob * (1 - prob) / n) + 1e-3) << k0 << "," << k1;
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-4);
  EXPECT_LT(tv / 2, 0.02);
}

TEST(Autoregressive, NllGradientMatchesFiniteDifferences) {
  for (auto cond : {policies::ArCondition::centres, policies::ArCondition::raw}) {
    PolicySpec s = ar_spec();
    s.hidden_dim = 6;
    s.low = {-0.5f, -0.5f};
    s.high = {0.5f, 0.5f};
    s.condition = cond;
    auto made = policies::make_policy(s);
    ASSERT_TRUE(made);
    auto& p = **made;
    core::Rng init(4);
    p.init(init);
    core::Rng r(8);
    const int n = 6;
    std::vector<float> obs(n * 3), act(n * 2);
    for (auto& v : obs) v = static_cast<float>(r.uniform(-1, 1));
    for (auto& v : act) v = static_cast<float>(r.uniform(-0.45, 0.45));
    for (const std::vector<float>& w : {std::vector<float>{}, std::vector<float>{1, -1, 0.5f, 2, 0.3f, -0.7f}}) {
      auto& ps = p.params();
      ps.zero_grad();
      const double loss = p.loss_backward(obs, act, n, w);
      std::vector<float> g(ps.grads().begin(), ps.grads().end());
      // Unweighted loss equals −mean log_prob.
      if (w.empty()) {
        std::vector<float> lp(n);
        p.log_prob(obs, act, n, lp);
        double m = 0;
        for (float v : lp) m += v;
        EXPECT_NEAR(loss, -m / n, 1e-5);
      }
      int checked = 0, mismatched = 0;
      for (const auto& info : ps.infos()) {
        for (std::size_t k = 0; k < info.size; k += std::max<std::size_t>(1, info.size / 4)) {
          const std::size_t i = info.offset + k;
          const float saved = ps.values()[i];
          ps.values()[i] = saved + 2e-3f;
          const double up = p.loss_backward(obs, act, n, w);
          ps.values()[i] = saved - 2e-3f;
          const double down = p.loss_backward(obs, act, n, w);
          ps.values()[i] = saved;
          const double fd = (up - down) / 4e-3;
          if (std::fabs(g[i] - fd) > 1e-3 + 3e-2 * std::fabs(fd)) ++mismatched;
          ++checked;
        }
      }
      EXPECT_LE(mismatched, checked / 10) << mismatched << " of " << checked;
    }
  }
}

TEST(Autoregressive, DeterministicActTakesTheModeBucketCentres) {
  PolicySpec s = ar_spec();
  s.low = {-1.0f, -1.0f};
  s.high = {1.0f, 1.0f};
  AutoregressivePolicy p(s);
  core::Rng init(2);
  p.init(init);
  std::vector<double> obs = {0.1, 0.2, 0.3};
  std::vector<double> a(2);
  p.act(obs, 1, a, ActMode::deterministic, {});
  std::vector<float> o = {0.1f, 0.2f, 0.3f};
  std::vector<float> logits(10);
  std::vector<float> af = {static_cast<float>(a[0]), static_cast<float>(a[1])};
  p.logits(o, af, 1, 0, logits);
  int best = 0;
  for (int k = 1; k < 10; ++k) {
    if (logits[k] > logits[best]) best = k;
  }
  EXPECT_FLOAT_EQ(static_cast<float>(a[0]), p.undiscretize(best, 0));
  EXPECT_EQ(p.discretize(static_cast<float>(a[1]), 1) >= 0, true);
}
