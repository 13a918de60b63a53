#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "tensor_test_util.hpp"
import mimic.tensor;

namespace {

namespace mt = mimic::tensor;
using mt::Shape;
using mt::Trans;
using tensor_test::random_values;

TEST(Matmul, AllTransposesMatchNaive) {
  const int m = 5, n = 7, k = 9;
  for (Trans ta : {Trans::no, Trans::yes})
    for (Trans tb : {Trans::no, Trans::yes}) {
      const Shape sa = ta == Trans::no ? Shape{m, k} : Shape{k, m};
      const Shape sb = tb == Trans::no ? Shape{k, n} : Shape{n, k};
      const auto a = random_values<double>(m * k, 1), b = random_values<double>(k * n, 2);
      std::vector<double> out(m * n, 3.0), ref(m * n, 3.0);
      mt::matmul<double>({out.data(), Shape{m, n}}, {a.data(), sa}, {b.data(), sb}, ta, tb, true);
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j)
          for (int p = 0; p < k; ++p)
            ref[i * n + j] +=
                (ta == Trans::no ? a[i * k + p] : a[p * m + i]) * (tb == Trans::no ? b[p * n + j] : b[j * k + p]);
      for (int i = 0; i < m * n; ++i) EXPECT_NEAR(out[i], ref[i], 1e-12);
    }
}

TEST(MatmulDeathTest, InnerMismatchNamesBothShapes) {
  std::vector<float> a(6), b(6), c(4);
  EXPECT_DEATH(mt::matmul<float>({c.data(), Shape{2, 2}}, {a.data(), Shape{2, 3}}, {b.data(), Shape{2, 3}}),
               "matmul: inner sizes differ \\(a, b\\) \\(2, 3\\) vs \\(2, 3\\)");
}

TEST(Bmm, BatchedAndSharedRightOperand) {
  const int batch = 3, m = 4, n = 6, k = 5;
  const auto a = random_values<float>(batch * m * k, 3), b = random_values<float>(batch * k * n, 4);
  std::vector<float> out(batch * m * n), shared(batch * m * n);
  mt::bmm<float>({out.data(), Shape{batch, m, n}}, {a.data(), Shape{batch, m, k}}, {b.data(), Shape{batch, k, n}});
  mt::bmm<float>({shared.data(), Shape{batch, m, n}}, {a.data(), Shape{batch, m, k}}, {b.data(), Shape{k, n}});
  for (int bi = 0; bi < batch; ++bi)
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) {
        float r = 0, rs = 0;
        for (int p = 0; p < k; ++p) {
          r += a[(bi * m + i) * k + p] * b[(bi * k + p) * n + j];
          rs += a[(bi * m + i) * k + p] * b[p * n + j];
        }
        EXPECT_NEAR(out[(bi * m + i) * n + j], r, 1e-5);
        EXPECT_NEAR(shared[(bi * m + i) * n + j], rs, 1e-5);
      }
}

TEST(Linear, MatchesXWtPlusBias) {
  const int rows = 6, in = 11, outf = 9;
  const auto x = random_values<float>(rows * in, 5), w = random_values<float>(outf * in, 6),
             b = random_values<float>(outf, 7);
  std::vector<float> y(rows * outf), y0(rows * outf);
  mt::linear<float>({y.data(), Shape{rows, outf}}, {x.data(), Shape{rows, in}}, {w.data(), Shape{outf, in}},
                    {b.data(), Shape{outf}});
  mt::linear<float>({y0.data(), Shape{rows, outf}}, {x.data(), Shape{rows, in}}, {w.data(), Shape{outf, in}}, {});
  for (int r = 0; r < rows; ++r)
    for (int j = 0; j < outf; ++j) {
      float s = 0;
      for (int p = 0; p < in; ++p) s += x[r * in + p] * w[j * in + p];
      EXPECT_NEAR(y[r * outf + j], s + b[j], 1e-5);
      EXPECT_NEAR(y0[r * outf + j], s, 1e-5);
    }
}

TEST(Transpose, SwapsLastTwoAxesAndAccumulates) {
  const auto x = random_values<double>(2 * 17 * 19, 8);
  std::vector<double> y(2 * 19 * 17, 1.0);
  mt::transpose<double>({y.data(), Shape{2, 19, 17}}, {x.data(), Shape{2, 17, 19}}, true);
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < 17; ++i)
      for (int j = 0; j < 19; ++j) EXPECT_EQ(y[(b * 19 + j) * 17 + i], 1.0 + x[(b * 17 + i) * 19 + j]);
}

TEST(ConcatSlice, ConcatThenSliceRoundTripsOnEveryAxis) {
  const auto a = random_values<float>(2 * 3 * 4, 9), b = random_values<float>(2 * 3 * 4 * 2, 10);
  for (int axis = 0; axis < 3; ++axis) {
    const Shape sa{2, 3, 4};
    const Shape sb = sa.with(axis, sa[axis] * 2);
    const Shape so = sa.with(axis, sa[axis] * 3);
    std::vector<float> out(so.numel());
    const mt::View<const float> parts[] = {{a.data(), sa}, {b.data(), sb}};
    mt::concat<float>({out.data(), so}, parts, axis);
    std::vector<float> ga(sa.numel()), gb(sb.numel());
    mt::slice<float>({ga.data(), sa}, {out.data(), so}, axis, 0);
    mt::slice<float>({gb.data(), sb}, {out.data(), so}, axis, sa[axis]);
    EXPECT_EQ(ga, a) << axis;
    EXPECT_EQ(std::vector<float>(gb.begin(), gb.end()), std::vector<float>(b.begin(), b.begin() + sb.numel()));
    // slice_backward puts the pieces back where they came from.
    std::vector<float> back(so.numel(), 0.f);
    mt::slice_backward<float>({back.data(), so}, {ga.data(), sa}, axis, 0);
    mt::slice_backward<float>({back.data(), so}, {gb.data(), sb}, axis, sa[axis]);
    EXPECT_EQ(back, out);
  }
}

TEST(Gather, RowsAndLastAxisWithBackward) {
  const auto x = random_values<double>(5 * 3, 11);
  const std::vector<std::int64_t> idx = {4, 0, 4, 2};
  std::vector<double> rows(4 * 3), dx(5 * 3, 0.0);
  mt::gather_rows<double>({rows.data(), Shape{4, 3}}, {x.data(), Shape{5, 3}}, idx);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(rows[i * 3 + j], x[idx[i] * 3 + j]);
  mt::gather_rows_backward<double>({dx.data(), Shape{5, 3}}, {rows.data(), Shape{4, 3}}, idx);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(dx[4 * 3 + j], 2 * x[4 * 3 + j]);
    EXPECT_EQ(dx[1 * 3 + j], 0.0);
  }
  const std::vector<std::int64_t> cls = {2, 0, 1, 1, 2};
  std::vector<double> picked(5), dl(15, 0.0);
  const std::vector<double> g = {1, 2, 3, 4, 5};
  mt::gather_last<double>({picked.data(), Shape{5}}, {x.data(), Shape{5, 3}}, cls);
  mt::gather_last_backward<double>({dl.data(), Shape{5, 3}}, {g.data(), Shape{5}}, cls);
  for (int r = 0; r < 5; ++r) {
    EXPECT_EQ(picked[r], x[r * 3 + cls[r]]);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(dl[r * 3 + j], j == cls[r] ? g[r] : 0.0);
  }
}

TEST(GatherDeathTest, IndexOutOfRange) {
  std::vector<float> x(6), out(3);
  const std::vector<std::int64_t> idx = {5};
  EXPECT_DEATH(mt::gather_rows<float>({out.data(), Shape{1, 3}}, {x.data(), Shape{2, 3}}, idx), "out of range");
}

TEST(LogSoftmax, MatchesNaiveAndGradientMatchesFiniteDifferences) {
  auto x = random_values<double>(3 * 5, 12);
  x[0] = 800.0;  // a huge logit must not overflow
  std::vector<double> y(15), dx(15, 0.0);
  const auto dy = random_values<double>(15, 13);
  mt::log_softmax<double>({y.data(), Shape{3, 5}}, {x.data(), Shape{3, 5}});
  for (int r = 1; r < 3; ++r) {
    double z = 0;
    for (int j = 0; j < 5; ++j) z += std::exp(x[r * 5 + j]);
    for (int j = 0; j < 5; ++j) EXPECT_NEAR(y[r * 5 + j], x[r * 5 + j] - std::log(z), 1e-12);
  }
  EXPECT_NEAR(y[0], 0.0, 1e-12);
  mt::log_softmax_backward<double>({dx.data(), Shape{3, 5}}, {y.data(), Shape{3, 5}}, {dy.data(), Shape{3, 5}});
  for (int i = 0; i < 15; ++i) {
    auto loss = [&](double delta) {
      auto xp = x;
      xp[i] += delta;
      std::vector<double> yp(15);
      mt::log_softmax<double>({yp.data(), Shape{3, 5}}, {xp.data(), Shape{3, 5}});
      double s = 0;
      for (int j = 0; j < 15; ++j) s += yp[j] * dy[j];
      return s;
    };
    EXPECT_NEAR(dx[i], (loss(1e-6) - loss(-1e-6)) / 2e-6, 1e-6);
  }
}

}  // namespace
