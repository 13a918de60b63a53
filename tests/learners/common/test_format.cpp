#include <gtest/gtest.h>

#include <limits>
import mimic.learners.common;

using mimic::learners::python_repr;

// Expected strings are what CPython 3.11 prints for repr(x).
TEST(PythonRepr, MatchesCPython) {
  EXPECT_EQ(python_repr(1.0), "1.0");
  EXPECT_EQ(python_repr(200.0), "200.0");
  EXPECT_EQ(python_repr(0.44), "0.44");
  EXPECT_EQ(python_repr(-14.292164424317901), "-14.292164424317901");
  EXPECT_EQ(python_repr(197.45), "197.45");
  EXPECT_EQ(python_repr(1e-05), "1e-05");
  EXPECT_EQ(python_repr(0.0001), "0.0001");
  EXPECT_EQ(python_repr(0.00012345), "0.00012345");
  EXPECT_EQ(python_repr(1e16), "1e+16");
  EXPECT_EQ(python_repr(1234567890123456.0), "1234567890123456.0");
  EXPECT_EQ(python_repr(1.5e300), "1.5e+300");
  EXPECT_EQ(python_repr(-0.0), "-0.0");
  EXPECT_EQ(python_repr(0.0), "0.0");
  EXPECT_EQ(python_repr(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(python_repr(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(python_repr(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(Fixed, MatchesPercentFormatting) {
  EXPECT_EQ(mimic::learners::fixed(1.82484010, 8), "1.82484010");
  EXPECT_EQ(mimic::learners::fixed(-0.5, 6), "-0.500000");
  EXPECT_EQ(mimic::learners::python_bool(true), "True");
}
