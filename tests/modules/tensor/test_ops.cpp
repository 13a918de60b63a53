#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tensor_test_util.hpp"
import mimic.tensor;

namespace {

namespace mt = mimic::tensor;
using mt::Shape;
using tensor_test::random_values;

TEST(Shape, SizesAxesAndText) {
  const Shape s{2, 3, 4};
  EXPECT_EQ(s.numel(), 24);
  EXPECT_EQ(s[-1], 4);
  EXPECT_EQ(s.outer(1), 2);
  EXPECT_EQ(s.inner(1), 4);
  EXPECT_EQ(s.without(1), (Shape{2, 4}));
  EXPECT_EQ(s.with(0, 5), (Shape{5, 3, 4}));
  EXPECT_TRUE(s.ends_with(Shape{3, 4}));
  EXPECT_FALSE(s.ends_with(Shape{2, 4}));
  EXPECT_STREQ(mt::to_text(s).text, "(2, 3, 4)");
  EXPECT_EQ(Shape{}.numel(), 1);
}

TEST(Binary, BroadcastsOverLeadingDims) {
  const Shape s{3, 2, 5};
  auto a = random_values<float>(30, 1), b = random_values<float>(10, 2), c = random_values<float>(5, 3);
  std::vector<float> out(30);
  mt::binary<float>(mt::Binary::sub, {out.data(), s}, {a.data(), s}, {b.data(), Shape{2, 5}});
  for (int i = 0; i < 30; ++i) EXPECT_EQ(out[i], a[i] - b[i % 10]);
  mt::binary<float>(mt::Binary::div, {out.data(), s}, {c.data(), Shape{5}}, {a.data(), s});
  for (int i = 0; i < 30; ++i) EXPECT_EQ(out[i], c[i % 5] / a[i]);
  mt::mul<float>({out.data(), s}, {b.data(), Shape{2, 5}}, {c.data(), Shape{5}});
  for (int i = 0; i < 30; ++i) EXPECT_EQ(out[i], b[i % 10] * c[i % 5]);
  mt::binary<float>(mt::Binary::max, {out.data(), s}, {a.data(), s}, {c.data(), Shape{5}});
  for (int i = 0; i < 30; ++i) EXPECT_EQ(out[i], std::max(a[i], c[i % 5]));
}

TEST(BinaryDeathTest, MismatchNamesOpAndBothShapes) {
  std::vector<float> a(6), b(6), out(6);
  EXPECT_DEATH(mt::add<float>({out.data(), Shape{2, 3}}, {a.data(), Shape{2, 3}}, {b.data(), Shape{3, 2}}),
               "binary: b does not broadcast to out \\(3, 2\\) vs \\(2, 3\\)");
}

// Reference values from the defining formulas, computed separately in long double.
long double reference_unary(mt::Unary op, long double x) {
  switch (op) {
    case mt::Unary::neg:
      return -x;
    case mt::Unary::exp:
      return std::exp(x);
    case mt::Unary::log:
      return std::log(x);
    case mt::Unary::tanh:
      return std::tanh(x);
    case mt::Unary::relu:
      return x > 0 ? x : 0;
    case mt::Unary::sigmoid:
      return 1 / (1 + std::exp(-x));
    case mt::Unary::softplus:
      return std::log(1 + std::exp(x));
    case mt::Unary::mish:
      return x * std::tanh(std::log(1 + std::exp(x)));
    case mt::Unary::square:
      return x * x;
    case mt::Unary::sqrt:
      return std::sqrt(x);
    case mt::Unary::abs:
      return std::fabs(x);
  }
  return 0;
}

const mt::Unary kUnaryOps[] = {mt::Unary::neg,    mt::Unary::exp,     mt::Unary::log,      mt::Unary::tanh,
                               mt::Unary::relu,   mt::Unary::sigmoid, mt::Unary::softplus, mt::Unary::mish,
                               mt::Unary::square, mt::Unary::sqrt,    mt::Unary::abs};

bool positive_domain(mt::Unary op) { return op == mt::Unary::log || op == mt::Unary::sqrt; }

TEST(Unary, MatchesDefinitionsAndFiniteDifferences) {
  for (mt::Unary op : kUnaryOps) {
    std::vector<double> x = random_values<double>(64, 7);
    for (auto& v : x) v = positive_domain(op) ? 0.1 + std::abs(v) * 3 : v * 6;  // spans ±6
    x.push_back(positive_domain(op) ? 2.0 : 0.37);
    const Shape s{std::int64_t(x.size())};
    std::vector<double> y(x.size()), dy = random_values<double>(std::int64_t(x.size()), 8), dx(x.size(), 0.5);
    mt::unary<double>(op, {y.data(), s}, {x.data(), s});
    mt::unary_backward<double>(op, {dx.data(), s}, {x.data(), s}, {y.data(), s}, {dy.data(), s});
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_NEAR(y[i], double(reference_unary(op, x[i])), 1e-12 * (1 + std::abs(y[i]))) << int(op) << " " << x[i];
      const double h = 1e-6;
      const double fd = double((reference_unary(op, x[i] + h) - reference_unary(op, x[i] - h)) / (2 * h));
      EXPECT_NEAR(dx[i] - 0.5, dy[i] * fd, 1e-6 * (1 + std::abs(fd))) << int(op) << " at " << x[i];
    }
  }
}

TEST(Unary, SoftplusAndMishAreStableAtExtremes) {
  const std::vector<float> x = {-100.f, -30.f, 30.f, 100.f};
  std::vector<float> sp(4), mi(4);
  mt::unary<float>(mt::Unary::softplus, {sp.data(), Shape{4}}, {x.data(), Shape{4}});
  mt::unary<float>(mt::Unary::mish, {mi.data(), Shape{4}}, {x.data(), Shape{4}});
  EXPECT_GT(sp[0], 0.f);
  EXPECT_LT(sp[0], 1e-40f);
  EXPECT_EQ(sp[3], 100.f);
  EXPECT_EQ(mi[3], 100.f);
  EXPECT_TRUE(mt::all_finite<float>({mi.data(), Shape{4}}));
  EXPECT_LE(std::abs(mi[0]), 1e-30f);
}

TEST(Clamp, ForwardAndGradientPassAtBounds) {
  const std::vector<double> x = {-3, -1, 0.5, 1, 4};
  std::vector<double> y(5), dx(5, 0), dy = {1, 2, 3, 4, 5};
  mt::clamp<double>({y.data(), Shape{5}}, {x.data(), Shape{5}}, -1.0, 1.0);
  EXPECT_EQ(y, (std::vector<double>{-1, -1, 0.5, 1, 1}));
  mt::clamp_backward<double>({dx.data(), Shape{5}}, {x.data(), Shape{5}}, {dy.data(), Shape{5}}, -1.0, 1.0);
  EXPECT_EQ(dx, (std::vector<double>{0, 2, 3, 4, 0}));
}

TEST(Reductions, SumMeanMaxAlongEveryAxisMatchNaiveLoops) {
  const Shape s{3, 4, 5};
  const auto x = random_values<double>(60, 11);
  for (int axis = 0; axis < 3; ++axis) {
    const Shape r = s.without(axis);
    std::vector<double> sum(r.numel(), 0), mean(r.numel(), 0), mx(r.numel()), acc(r.numel(), 1.0);
    mt::sum_axis<double>({sum.data(), r}, {x.data(), s}, axis);
    mt::mean_axis<double>({mean.data(), s.with(axis, 1)}, {x.data(), s}, axis);
    mt::max_axis<double>({mx.data(), r}, {x.data(), s}, axis);
    mt::sum_axis<double>({acc.data(), r}, {x.data(), s}, axis, true);
    std::vector<double> want(r.numel(), 0), want_max(r.numel(), -1e300);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 5; ++k) {
          const int idx[3] = {i, j, k};
          int o = 0;
          for (int a = 0; a < 3; ++a)
            if (a != axis) o = o * int(s.dims[a]) + idx[a];
          want[o] += x[(i * 4 + j) * 5 + k];
          want_max[o] = std::max(want_max[o], x[(i * 4 + j) * 5 + k]);
        }
    for (std::int64_t o = 0; o < r.numel(); ++o) {
      EXPECT_NEAR(sum[o], want[o], 1e-12);
      EXPECT_NEAR(mean[o], want[o] / double(s.dims[axis]), 1e-12);
      EXPECT_EQ(mx[o], want_max[o]);
      EXPECT_NEAR(acc[o], 1.0 + want[o], 1e-12);
    }
    // broadcast_axis is the adjoint of sum_axis: <sum(x), g> == <x, broadcast(g)>.
    const auto g = random_values<double>(r.numel(), 12);
    std::vector<double> bg(60);
    mt::broadcast_axis<double>({bg.data(), s}, {g.data(), r}, axis);
    double lhs = 0, rhs = 0;
    for (std::int64_t o = 0; o < r.numel(); ++o) lhs += want[o] * g[o];
    for (int i = 0; i < 60; ++i) rhs += x[i] * bg[i];
    EXPECT_NEAR(lhs, rhs, 1e-12);
  }
}

TEST(Reductions, LeadingBroadcastAndSumAll) {
  const auto x = random_values<float>(24, 5);
  std::vector<float> out(4, 2.0f), back(24, 0.f);
  mt::reduce_leading<float>({out.data(), Shape{4}}, {x.data(), Shape{2, 3, 4}}, true);
  for (int j = 0; j < 4; ++j) {
    float s = 2.0f;
    for (int r = 0; r < 6; ++r) s += x[r * 4 + j];
    EXPECT_FLOAT_EQ(out[j], s);
  }
  mt::broadcast_leading<float>({back.data(), Shape{6, 4}}, {out.data(), Shape{4}});
  for (int i = 0; i < 24; ++i) EXPECT_EQ(back[i], out[i % 4]);
  float s = 0;
  for (float v : x) s += v;
  EXPECT_EQ(mt::sum_all<float>({x.data(), Shape{24}}), s);
}

TEST(Elementwise, AxpbyFillCopyAndFiniteFlag) {
  std::vector<float> out(3, std::numeric_limits<float>::quiet_NaN());
  const std::vector<float> x = {1, 2, 3};
  mt::axpby<float>({out.data(), Shape{3}}, 2.0f, {x.data(), Shape{3}}, 0.0f);  // beta 0 ignores the NaNs
  EXPECT_EQ(out, (std::vector<float>{2, 4, 6}));
  mt::axpby<float>({out.data(), Shape{3}}, 1.0f, {x.data(), Shape{3}}, -1.0f);
  EXPECT_EQ(out, (std::vector<float>{-1, -2, -3}));
  mt::add_scalar<float>({out.data(), Shape{3}}, {x.data(), Shape{3}}, 0.5f);
  EXPECT_EQ(out, (std::vector<float>{1.5f, 2.5f, 3.5f}));
  EXPECT_TRUE(mt::all_finite<float>({out.data(), Shape{3}}));
  out[1] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(mt::all_finite<float>({out.data(), Shape{3}}));
  mt::fill<float>({out.data(), Shape{3}}, 7.0f);
  mt::copy<float>({out.data(), Shape{3}}, {x.data(), Shape{1, 3}});
  EXPECT_EQ(out, x);
}

TEST(Tensor, KernelsDeduceTheScalarFromTheOutput) {
  mt::Tensor a(Shape{2, 3}, 2.0f), b(Shape{3}, 0.5f), out(Shape{2, 3});
  mt::add(out.view(), a.view(), b.view());  // mutable views convert to inputs without <float>
  mt::unary(mt::Unary::square, out.view(), out.view());
  for (std::int64_t i = 0; i < 6; ++i) EXPECT_EQ(out[i], 6.25f);
  mt::TensorD m(Shape{2, 2}, 1.0), r(Shape{2, 2});
  mt::matmul(r.view(), m.view(), m.view());
  EXPECT_EQ(r[0], 2.0);
}

TEST(Tensor, OwningTensorAndViews) {
  mt::Tensor t(Shape{2, 3}, 1.5f);
  EXPECT_EQ(t.numel(), 6);
  mt::ViewF v = t;
  v[4] = 2.0f;
  EXPECT_EQ(t[4], 2.0f);
  EXPECT_EQ(v.row(1).shape, (Shape{3}));
  EXPECT_EQ(v.row(1)[1], 2.0f);
  EXPECT_EQ(v.rows(1, 1).shape, (Shape{1, 3}));
  EXPECT_EQ(v.reshape(Shape{3, 2}).shape, (Shape{3, 2}));
  mt::CViewF c = v;
  EXPECT_EQ(c.data, t.data());
  const std::vector<double> vals = {1, 2, 3, 4};
  mt::TensorD d(Shape{2, 2}, vals);
  EXPECT_EQ(d[3], 4.0);
}

}  // namespace
