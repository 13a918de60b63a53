#include <gtest/gtest.h>

#include <cstdint>
#include <vector>
import mimic.checkpoint;

using mimic::checkpoint::DType;
using mimic::checkpoint::NamedTensor;

TEST(NamedTensor, FactoriesCopyValuesAndShape) {
  const std::vector<float> v = {1.f, -2.f, 3.5f, 0.f, 7.f, 8.f};
  const auto t = NamedTensor::from_f32("w", {2, 3}, v);
  EXPECT_EQ(t.dtype, DType::f32);
  EXPECT_EQ(t.numel(), 6);
  EXPECT_EQ(t.data.size(), 24u);
  ASSERT_EQ(t.f32().size(), 6u);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(t.f32()[i], v[i]);
  const auto d = t.to_f64();
  EXPECT_EQ(d[2], 3.5);
}

TEST(NamedTensor, ScalarHasOneElement) {
  const std::vector<std::int64_t> v = {42};
  const auto t = NamedTensor::from_i64("step", {}, v);
  EXPECT_EQ(t.numel(), 1);
  EXPECT_EQ(t.i64()[0], 42);
}

TEST(NamedTensor, ShapeString) {
  const std::vector<std::int64_t> s = {256, 11};
  EXPECT_EQ(mimic::checkpoint::shape_string(s), "[256, 11]");
  EXPECT_EQ(mimic::checkpoint::shape_string({}), "[]");
}

TEST(NamedTensorDeathTest, WrongDtypeAccessAborts) {
  const std::vector<double> v = {1.0};
  const auto t = NamedTensor::from_f64("x", {1}, v);
  EXPECT_DEATH((void)t.f32(), "accessed as f32");
}

TEST(NamedTensorDeathTest, SizeMismatchAborts) {
  const std::vector<float> v = {1.f, 2.f};
  EXPECT_DEATH((void)NamedTensor::from_f32("x", {3}, v), "does not match the shape");
}
