#include <gtest/gtest.h>
import mimic.core;

TEST(CheckDeathTest, NamesFunctionFileAndLine) {
  EXPECT_DEATH(mimic::core::check(false, "shape (2, 3) vs (3, 2)"),
               "check failed in .*TestBody.*test_check.cpp:[0-9]+\\): shape \\(2, 3\\) vs \\(3, 2\\)");
}

TEST(Check, PassingCheckDoesNothing) { mimic::core::check(true, "never printed"); }
