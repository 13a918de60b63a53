#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>
import mimic.core;

using mimic::core::Rng;
using mimic::core::RngState;

// Known-answer vectors of Philox4x32-10 from the Random123 distribution (kat_vectors).
TEST(Rng, PhiloxKnownAnswerZero) {
  Rng rng(0, 0);
  EXPECT_EQ(rng.next_u32(), 0x6627e8d5u);
  EXPECT_EQ(rng.next_u32(), 0xe169c58du);
  EXPECT_EQ(rng.next_u32(), 0xbc57ac4cu);
  EXPECT_EQ(rng.next_u32(), 0x9b00dbd8u);
}

TEST(Rng, PhiloxKnownAnswerAllOnes) {
  RngState s;
  s.seed = ~0ull;
  s.stream = ~0ull;
  s.counter = ~0ull;
  Rng rng = Rng::from_state(s);
  EXPECT_EQ(rng.next_u32(), 0x408f276du);
  EXPECT_EQ(rng.next_u32(), 0x41c83b0eu);
  EXPECT_EQ(rng.next_u32(), 0xa20bc7c6u);
  EXPECT_EQ(rng.next_u32(), 0x6d5451fdu);
}

TEST(Rng, SameSeedSameSequenceAndStateRoundTrips) {
  Rng a(42), b(42);
  for (int i = 0; i < 7; ++i) (void)a.normal(), (void)b.normal();
  Rng c = Rng::from_state(a.state());
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    EXPECT_EQ(x, c.normal());
  }
}

TEST(Rng, SplitStreamsDifferAndDoNotConsumeParent) {
  Rng parent(7);
  Rng before = Rng::from_state(parent.state());
  Rng child0 = parent.split(0), child1 = parent.split(1);
  EXPECT_NE(child0.next_u64(), child1.next_u64());
  EXPECT_EQ(parent.next_u64(), before.next_u64());
}

TEST(Rng, UniformMomentsAndRange) {
  Rng rng(1);
  const int n = 200000;
  double sum = 0, sq = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sq += u * u;
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 0.002);
}

TEST(Rng, NormalMoments) {
  Rng rng(2);
  const int n = 200000;
  std::vector<float> xs(n);
  rng.fill_normal(xs);
  double sum = 0, sq = 0, quart = 0;
  for (float x : xs) sum += x, sq += double(x) * x, quart += std::pow(double(x), 4);
  EXPECT_NEAR(sum / n, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(sq / n, 1.0, 0.015);
  EXPECT_NEAR(quart / n, 3.0, 0.1);
  double s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    s2 += x * x;
  }
  EXPECT_NEAR(s2 / n, 1.0, 0.015);
}

TEST(Rng, BelowIsUniform) {
  Rng rng(3);
  std::vector<int> counts(7, 0);
  const int n = 70000;
  for (int i = 0; i < n; ++i) counts[rng.below(7)]++;
  // Chi-square with 6 degrees of freedom; 22.46 is the 0.999 quantile.
  double chi2 = 0;
  for (int c : counts) chi2 += (c - n / 7.0) * (c - n / 7.0) / (n / 7.0);
  EXPECT_LT(chi2, 22.46);
}

TEST(Rng, CategoricalMatchesWeightsAndLogits) {
  Rng rng(4);
  const std::vector<double> w = {0.1, 0.0, 0.6, 0.3};
  const std::vector<float> logits = {std::log(0.1f), -1e30f, std::log(0.6f), std::log(0.3f)};
  std::vector<int> cw(4, 0), cl(4, 0);
  const int n = 100000;
  for (int i = 0; i < n; ++i) cw[rng.categorical(w)]++, cl[rng.categorical_logits(logits)]++;
  EXPECT_EQ(cw[1], 0);
  EXPECT_EQ(cl[1], 0);
  for (int k : {0, 2, 3}) {
    const double sd = std::sqrt(w[k] * (1 - w[k]) / n);
    EXPECT_NEAR(cw[k] / double(n), w[k], 5 * sd);
    EXPECT_NEAR(cl[k] / double(n), w[k], 5 * sd);
  }
}

TEST(Rng, PermutationIsAPermutationAndUnbiased) {
  Rng rng(5);
  std::vector<std::int64_t> p(10);
  std::vector<int> first(10, 0);
  for (int trial = 0; trial < 20000; ++trial) {
    rng.permutation(p);
    std::vector<std::int64_t> sorted = p;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 10; ++i) ASSERT_EQ(sorted[i], i);
    first[p[0]]++;
  }
  for (int c : first) EXPECT_NEAR(c, 2000, 5 * std::sqrt(2000 * 0.9));
}
