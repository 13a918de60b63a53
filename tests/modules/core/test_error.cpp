#include <gtest/gtest.h>

#include <string>
import mimic.core;

using mimic::core::Error;
using mimic::core::ErrorCode;
using mimic::core::Expected;
using mimic::core::make_error;

namespace {

Expected<int> parse_positive(int x) {
  if (x <= 0) return make_error(ErrorCode::invalid_argument, "value " + std::to_string(x) + " is not positive");
  return x;
}

}  // namespace

TEST(Error, DescribeJoinsContextOutermostFirst) {
  const Error e =
      make_error(ErrorCode::corrupt, "checksum mismatch").with_context("tensor 'w'").with_context("ckpt.bin");
  EXPECT_EQ(e.describe(), "ckpt.bin: tensor 'w': checksum mismatch");
  EXPECT_EQ(mimic::core::error_code_name(e.code), "corrupt");
}

TEST(Expected, HoldsValueOrError) {
  auto ok = parse_positive(3);
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ(*ok, 3);
  auto bad = parse_positive(-1);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(bad.error().message, "value -1 is not positive");
}

TEST(Expected, VoidSpecialisation) {
  Expected<void> ok;
  EXPECT_TRUE(ok);
  Expected<void> bad = make_error(ErrorCode::io, "disk full");
  EXPECT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "disk full");
}

TEST(ExpectedDeathTest, ValueOnErrorAbortsWithTheError) {
  auto bad = parse_positive(0);
  EXPECT_DEATH((void)bad.value(), "value 0 is not positive");
}
