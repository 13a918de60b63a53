#include <gtest/gtest.h>

#include <vector>
import mimic.learners.common;

TEST(Wilson, KnownValues) {
  // Reference values from the closed form (e.g. statsmodels proportion_confint(method="wilson")).
  const auto a = mimic::learners::wilson_interval(44, 100);
  EXPECT_NEAR(a.low, 0.34672026630160796, 1e-12);
  EXPECT_NEAR(a.high, 0.5377189534832302, 1e-12);
  const auto b = mimic::learners::wilson_interval(100, 100);
  EXPECT_NEAR(b.low, 0.9630065017930143, 1e-12);
  EXPECT_DOUBLE_EQ(b.high, 1.0);
}

TEST(Stats, MeanAndSampleSd) {
  const std::vector<double> v = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(mimic::learners::mean(v), 2.5);
  EXPECT_NEAR(mimic::learners::sample_sd(v), 1.2909944487358056, 1e-15);
}
