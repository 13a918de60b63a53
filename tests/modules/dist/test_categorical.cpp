#include <gtest/gtest.h>

#include <cmath>
#include <vector>
import mimic.core;
import mimic.dist;

namespace {

double ref_lse(const double* r, int k) {
  double m = r[0], s = 0;
  for (int c = 1; c < k; ++c) m = std::max(m, r[c]);
  for (int c = 0; c < k; ++c) s += std::exp(r[c] - m);
  return m + std::log(s);
}

TEST(Categorical, LogProbEntropyAndLogSoftmax) {
  const int B = 2, K = 4;
  const std::vector<float> logits = {0.0f, 1.0f, 2.0f, 3.0f, 100.0f, 100.0f, -100.0f, 100.0f};
  const std::vector<int> labels = {2, 1};
  std::vector<float> lp(B), ent(B), ls(B * K);
  mimic::dist::categorical_log_prob(lp, logits, labels, B, K);
  mimic::dist::categorical_entropy(ent, logits, B, K);
  mimic::dist::categorical_log_softmax(ls, logits, B, K);
  for (int b = 0; b < B; ++b) {
    std::vector<double> r(logits.begin() + b * K, logits.begin() + (b + 1) * K);
    const double lse = ref_lse(r.data(), K);
    EXPECT_NEAR(lp[b], r[labels[b]] - lse, 1e-5);
    double h = 0;
    for (int c = 0; c < K; ++c) {
      h -= std::exp(r[c] - lse) * (r[c] - lse);
      EXPECT_NEAR(ls[b * K + c], r[c] - lse, 1e-5);
    }
    EXPECT_NEAR(ent[b], h, 1e-5);
  }
  EXPECT_NEAR(ent[1], std::log(3.0), 1e-5);  // large logits do not overflow
}

TEST(Categorical, SamplingFrequenciesAndMode) {
  const int B = 30000, K = 3;
  std::vector<float> logits(B * K);
  for (int b = 0; b < B; ++b) logits[b * K] = 0, logits[b * K + 1] = std::log(2.0f), logits[b * K + 2] = std::log(7.0f);
  std::vector<int> labels(B);
  mimic::core::Rng rng(3);
  mimic::dist::categorical_sample(labels, logits, B, K, rng);
  double count[3] = {0, 0, 0};
  for (int l : labels) count[l] += 1;
  const double p[3] = {0.1, 0.2, 0.7};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(count[c] / B, p[c], 5 * std::sqrt(p[c] * (1 - p[c]) / B));
  std::vector<int> mode(B);
  mimic::dist::categorical_mode(mode, logits, B, K);
  EXPECT_EQ(mode[0], 2);
}

TEST(Categorical, FusedNllGradientMatchesFiniteDifferences) {
  const int B = 3, K = 5;
  mimic::core::Rng rng(12);
  std::vector<float> logits(B * K), d(B * K);
  for (auto& x : logits) x = float(rng.uniform(-3, 3));
  const std::vector<int> labels = {0, 4, 2};
  const float loss = mimic::dist::categorical_nll_forward_backward(d, logits, labels, B, K);
  auto nll = [&](const std::vector<double>& l) {
    double s = 0;
    for (int b = 0; b < B; ++b) s -= l[b * K + labels[b]] - ref_lse(l.data() + b * K, K);
    return s / B;
  };
  std::vector<double> ld(logits.begin(), logits.end());
  EXPECT_NEAR(loss, nll(ld), 1e-5);
  for (size_t i = 0; i < ld.size(); ++i) {
    const double keep = ld[i], h = 1e-6;
    ld[i] = keep + h;
    const double up = nll(ld);
    ld[i] = keep - h;
    const double dn = nll(ld);
    ld[i] = keep;
    EXPECT_NEAR(d[i], (up - dn) / (2 * h), 1e-5) << i;
  }
}

TEST(CategoricalDeath, BadLabelsAndShapes) {
  std::vector<float> logits(6), lp(2);
  std::vector<int> bad = {0, 3};
  EXPECT_DEATH(mimic::dist::categorical_log_prob(lp, logits, bad, 2, 3), "label 3 outside \\[0, 3\\)");
  std::vector<int> one = {0};
  EXPECT_DEATH(mimic::dist::categorical_log_prob(lp, logits, one, 2, 3), "labels has 1 entries, expected \\(2\\)");
  EXPECT_DEATH(mimic::dist::categorical_log_prob(lp, logits, bad, 2, 4), "logits have 6 floats, expected \\(2 x 4\\)");
}

}  // namespace
