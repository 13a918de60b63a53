#include <gtest/gtest.h>

#include <cstddef>
#include <vector>
import mimic.core;

TEST(Hasher, Fnv1aKnownValuesAndBitwiseSensitivity) {
  mimic::core::Hasher empty;
  EXPECT_EQ(empty.digest(), 0xcbf29ce484222325ull);
  mimic::core::Hasher a;
  a.update("a");
  EXPECT_EQ(a.digest(), 0xaf63dc4c8601ec8cull);
  std::vector<float> x = {0.0f, 1.0f}, y = {-0.0f, 1.0f};
  mimic::core::Hasher hx, hy;
  hx.update(x);
  hy.update(y);
  EXPECT_NE(hx.digest(), hy.digest());
}
