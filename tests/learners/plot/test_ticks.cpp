#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>
import mimic.learners.plot;

namespace plot = mimic::learners::plot;

TEST(NiceTicks, CoversTheRangeWithRoundSteps) {
  const auto t = plot::nice_ticks(0.0, 1.0, 6);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.back(), 1.0);
  EXPECT_DOUBLE_EQ(t[1], 0.2);
  // Index-based positions: no 0.30000000000000004 style drift.
  EXPECT_EQ(t[3], 3 * 0.2);
}

TEST(NiceTicks, StepsAreOneTwoTwoPointFiveOrFiveTimesAPowerOfTen) {
  for (double hi : {0.7, 3.0, 17.0, 240.0, 3500.0, 0.012}) {
    const auto t = plot::nice_ticks(0.0, hi, 6);
    ASSERT_GE(t.size(), 3u) << hi;
    const double step = t[1] - t[0];
    const double m = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
    EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 2.5) < 1e-9 || std::abs(m - 5) < 1e-9)
        << "hi " << hi << " step " << step;
    EXPECT_GE(t.front(), 0.0);
    EXPECT_LE(t.back(), hi + 1e-12);
    EXPECT_LE(t.size(), 11u);
  }
}

TEST(NiceTicks, NegativeAndFlatRanges) {
  const auto t = plot::nice_ticks(-1.8, 0.4, 6);
  ASSERT_FALSE(t.empty());
  EXPECT_GE(t.front(), -1.8);
  EXPECT_LE(t.back(), 0.4);
  bool has_zero = false;
  for (double v : t) has_zero = has_zero || v == 0.0;
  EXPECT_TRUE(has_zero);
  EXPECT_GE(plot::nice_ticks(3.0, 3.0, 5).size(), 2u);  // a flat series still gets an axis
  EXPECT_TRUE(plot::nice_ticks(NAN, 1.0, 5).empty());
}

TEST(LogTicks, DecadesAndFineSteps) {
  EXPECT_EQ(plot::log_ticks(1e-4, 1e-1), (std::vector<double>{1e-4, 1e-3, 1e-2, 1e-1}));
  const auto fine = plot::log_ticks(1.0, 10.0);
  EXPECT_EQ(fine, (std::vector<double>{1.0, 2.0, 5.0, 10.0}));
  EXPECT_TRUE(plot::log_ticks(0.0, 1.0).empty());
}

TEST(TickLabel, DecimalsFollowTheStep) {
  EXPECT_EQ(plot::tick_label(0.2, 0.2), "0.2");
  EXPECT_EQ(plot::tick_label(0.25, 0.25), "0.25");
  EXPECT_EQ(plot::tick_label(1000, 500), "1000");
  EXPECT_EQ(plot::tick_label(1e-17, 0.5), "0");
  EXPECT_EQ(plot::tick_label(2e7, 1e7), "2e+07");
  EXPECT_EQ(plot::tick_label(-1.5, 0.5), "-1.5");
}

TEST(ShortNumber, RoundTripsWithFewestDigits) {
  EXPECT_EQ(plot::short_number(0.001), "0.001");
  EXPECT_EQ(plot::short_number(200.0), "200");
  EXPECT_EQ(plot::short_number(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(plot::short_number(1e-5), "1e-05");
  EXPECT_EQ(plot::short_number(1.5e-5), "1.5e-05");
  EXPECT_EQ(plot::short_number(123456.0), "123456");
  EXPECT_EQ(plot::short_number(1e16), "1e+16");
  EXPECT_EQ(plot::short_number(-0.25), "-0.25");
  EXPECT_EQ(plot::short_number(0.0001), "0.0001");
}
