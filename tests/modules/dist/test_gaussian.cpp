#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>
import mimic.core;
import mimic.dist;

namespace {

using mimic::dist::GaussianConfig;

// Reference from docs/algorithms.md §1.5 and §3 in double: σ = exp(clamp(ls)) + ε.
double ref_nll(const std::vector<double>& out, const std::vector<double>& a, int B, int A, const GaussianConfig& c) {
  double total = 0;
  for (int b = 0; b < B; ++b)
    for (int j = 0; j < A; ++j) {
      double ls = out[b * 2 * A + A + j];
      if (c.clamp_log_std) ls = std::clamp(ls, double(c.log_std_min), double(c.log_std_max));
      const double sigma = std::exp(ls) + c.std_eps, mu = out[b * 2 * A + j], d = a[b * A + j] - mu;
      total += d * d / (2 * sigma * sigma) + std::log(sigma) + 0.5 * std::log(2 * std::numbers::pi);
    }
  return total / B;
}

TEST(Gaussian, LogProbAndEntropyMatchClosedForm) {
  const int B = 3, A = 2;
  const std::vector<float> out = {0.1f,  -0.2f, 0.0f, -1.0f,  // row 0: μ, logσ
                                  1.0f,  2.0f,  3.0f, -7.0f,  // row 1: logσ clamped to 2 and −5
                                  -0.5f, 0.5f,  0.3f, 0.4f};
  const std::vector<float> act = {0.3f, 0.1f, -1.0f, 2.5f, 0.0f, 0.0f};
  const auto g = mimic::dist::split_mean_log_std(out, B, A);
  std::vector<float> lp(B), ent(B);
  GaussianConfig cfg;
  mimic::dist::gaussian_log_prob(lp, g, act, cfg);
  mimic::dist::gaussian_entropy(ent, g, cfg);
  for (int b = 0; b < B; ++b) {
    double want = 0, want_h = 0;
    for (int j = 0; j < A; ++j) {
      const double ls = std::clamp(double(out[b * 4 + 2 + j]), -5.0, 2.0);
      const double s = std::exp(ls) + 1e-8, d = act[b * A + j] - out[b * 4 + j];
      want += -d * d / (2 * s * s) - std::log(s) - 0.5 * std::log(2 * std::numbers::pi);
      want_h += 0.5 + 0.5 * std::log(2 * std::numbers::pi) + std::log(s);
    }
    EXPECT_NEAR(lp[b], want, 1e-5 * (1 + std::abs(want))) << b;
    EXPECT_NEAR(ent[b], want_h, 1e-5 * (1 + std::abs(want_h))) << b;
  }
  // 571 RLPolicy: no clamp, σ = exp(logσ) exactly.
  GaussianConfig raw{.clamp_log_std = false, .std_eps = 0.0f};
  mimic::dist::gaussian_log_prob(lp, g, act, raw);
  const double d = act[3] - out[5], s = std::exp(-7.0);
  const double want1 = -std::pow(act[2] - out[4], 2) / (2 * std::exp(6.0)) - 3.0 -
                       0.5 * std::log(2 * std::numbers::pi) - d * d / (2 * s * s) + 7.0 -
                       0.5 * std::log(2 * std::numbers::pi);
  EXPECT_NEAR(lp[1], want1, 1e-5 * std::abs(want1));
}

TEST(Gaussian, SamplesHaveTheRightMoments) {
  const int B = 20000, A = 2;
  std::vector<float> out(B * 2 * A);
  for (int b = 0; b < B; ++b) {
    out[b * 4 + 0] = 1.5f;
    out[b * 4 + 1] = -2.0f;
    out[b * 4 + 2] = std::log(0.5f);
    out[b * 4 + 3] = 10.0f;  // clamped to 2 → σ = e²
  }
  std::vector<float> act(B * A);
  mimic::core::Rng rng(8);
  ASSERT_TRUE(mimic::dist::gaussian_sample(act, mimic::dist::split_mean_log_std(out, B, A), {}, rng));
  double m0 = 0, m1 = 0, s0 = 0, s1 = 0;
  for (int b = 0; b < B; ++b) m0 += act[b * 2], m1 += act[b * 2 + 1];
  m0 /= B, m1 /= B;
  for (int b = 0; b < B; ++b) s0 += std::pow(act[b * 2] - m0, 2), s1 += std::pow(act[b * 2 + 1] - m1, 2);
  s0 = std::sqrt(s0 / B), s1 = std::sqrt(s1 / B);
  const double e2 = std::exp(2.0);
  EXPECT_NEAR(m0, 1.5, 5 * 0.5 / std::sqrt(B));
  EXPECT_NEAR(m1, -2.0, 5 * e2 / std::sqrt(B));
  EXPECT_NEAR(s0, 0.5, 0.02);
  EXPECT_NEAR(s1, e2, 0.02 * e2);
  std::vector<float> mode(B * A);
  mimic::dist::gaussian_mode(mode, mimic::dist::split_mean_log_std(out, B, A));
  EXPECT_EQ(mode[0], 1.5f);
  // Same seed, same samples.
  std::vector<float> again(B * A);
  mimic::core::Rng rng2(8);
  mimic::dist::gaussian_sample(again, mimic::dist::split_mean_log_std(out, B, A), {}, rng2);
  EXPECT_EQ(again, act);
}

TEST(Gaussian, FusedNllGradientMatchesFiniteDifferences) {
  const int B = 4, A = 3;
  mimic::core::Rng rng(21);
  for (const GaussianConfig& cfg : {GaussianConfig{}, GaussianConfig{.clamp_log_std = false, .std_eps = 0.0f}}) {
    std::vector<float> out(B * 2 * A), act(B * A), d(B * 2 * A);
    for (auto& x : out) x = float(rng.uniform(-1.5, 1.5));
    out[A] = -6.0f;             // below the clamp: zero gradient under clamping
    out[2 * A + A + 1] = 2.5f;  // above it
    for (auto& x : act) x = float(rng.uniform(-2, 2));
    const float loss = mimic::dist::gaussian_nll_forward_backward(d, out, act, B, A, cfg);
    std::vector<double> od(out.begin(), out.end()), ad(act.begin(), act.end());
    EXPECT_NEAR(loss, ref_nll(od, ad, B, A, cfg), 1e-5 * (1 + std::abs(loss)));
    for (size_t i = 0; i < od.size(); ++i) {
      const double h = 1e-6, keep = od[i];
      od[i] = keep + h;
      const double up = ref_nll(od, ad, B, A, cfg);
      od[i] = keep - h;
      const double dn = ref_nll(od, ad, B, A, cfg);
      od[i] = keep;
      EXPECT_NEAR(d[i], (up - dn) / (2 * h), 1e-4 * (1 + std::abs(d[i]))) << "entry " << i;
    }
    // log_prob agrees with the fused loss.
    std::vector<float> lp(B);
    mimic::dist::gaussian_log_prob(lp, mimic::dist::split_mean_log_std(out, B, A), act, cfg);
    double mean = 0;
    for (float x : lp) mean += x;
    EXPECT_NEAR(-mean / B, loss, 1e-5 * (1 + std::abs(loss)));
  }
}

TEST(GaussianDeath, ShapeMismatchNamesBothShapes) {
  std::vector<float> out(12), act(5), d(12);
  EXPECT_DEATH(mimic::dist::gaussian_nll_forward_backward(d, out, act, 3, 2, {}),
               "gaussian_nll_forward_backward: actions has 5 floats, expected \\(3 x 2\\)");
  EXPECT_DEATH(mimic::dist::split_mean_log_std(out, 2, 2),
               "split_mean_log_std: out has 12 floats, expected \\(2 x 4\\)");
}

}  // namespace
