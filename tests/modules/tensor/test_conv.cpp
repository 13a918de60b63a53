#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "tensor_test_util.hpp"
import mimic.tensor;

namespace {

namespace mt = mimic::tensor;
using mt::Shape;
using tensor_test::random_values;

struct ConvCase {
  int batch, in_ch, out_ch, length, kernel, stride, padding;
};

// The U-Net's blocks (k 5 pad 2, k 1, downsample k 3 s 2 p 1, upsample k 4 s 2 p 1) and ragged ones.
const ConvCase kCases[] = {{2, 3, 4, 12, 5, 1, 2}, {3, 5, 2, 7, 1, 1, 0},   {2, 4, 4, 16, 3, 2, 1},
                           {2, 3, 6, 8, 4, 2, 1},  {1, 40, 37, 9, 5, 1, 2}, {2, 2, 3, 5, 3, 3, 0},
                           {1, 2, 2, 3, 5, 1, 3},  {2, 33, 70, 6, 3, 1, 1}};

// Direct formula: y[b, o, t] = bias[o] + Σ_i Σ_k w[o, i, k]·x[b, i, t·s + k − p] (zero outside).
template <class T>
std::vector<T> conv_direct(const ConvCase& c, const std::vector<T>& x, const std::vector<T>& w,
                           const std::vector<T>& bias, std::int64_t lout) {
  std::vector<T> y(std::size_t(c.batch * c.out_ch * lout));
  for (int b = 0; b < c.batch; ++b)
    for (int o = 0; o < c.out_ch; ++o)
      for (std::int64_t t = 0; t < lout; ++t) {
        double s = bias[o];
        for (int i = 0; i < c.in_ch; ++i)
          for (int k = 0; k < c.kernel; ++k) {
            const std::int64_t u = t * c.stride + k - c.padding;
            if (u >= 0 && u < c.length)
              s += double(w[(o * c.in_ch + i) * c.kernel + k]) * x[(b * c.in_ch + i) * c.length + u];
          }
        y[(b * c.out_ch + o) * lout + t] = T(s);
      }
  return y;
}

// Σ_b Σ_t dy[b, o, t]: the bias gradient of channel o, for both convolutions.
double dy_channel_sum(const ConvCase& c, const std::vector<double>& dy, int o, std::int64_t lout) {
  double s = 0;
  for (int b = 0; b < c.batch; ++b)
    for (std::int64_t t = 0; t < lout; ++t) s += dy[(b * c.out_ch + o) * lout + t];
  return s;
}

// Direct formula of PyTorch's conv_transpose1d: y[b, o, t·s + k − p] += x[b, i, t]·w[i, o, k].
template <class T>
std::vector<T> conv_transpose_direct(const ConvCase& c, const std::vector<T>& x, const std::vector<T>& w,
                                     const std::vector<T>& bias, std::int64_t lout) {
  std::vector<double> y(std::size_t(c.batch * c.out_ch * lout), 0.0);
  for (int b = 0; b < c.batch; ++b)
    for (int o = 0; o < c.out_ch; ++o)
      for (std::int64_t t = 0; t < lout; ++t) y[(b * c.out_ch + o) * lout + t] = bias[o];
  for (int b = 0; b < c.batch; ++b)
    for (int i = 0; i < c.in_ch; ++i)
      for (int t = 0; t < c.length; ++t)
        for (int o = 0; o < c.out_ch; ++o)
          for (int k = 0; k < c.kernel; ++k) {
            const std::int64_t u = std::int64_t(t) * c.stride + k - c.padding;
            if (u >= 0 && u < lout)
              y[(b * c.out_ch + o) * lout + u] +=
                  double(x[(b * c.in_ch + i) * c.length + t]) * w[(i * c.out_ch + o) * c.kernel + k];
          }
  return std::vector<T>(y.begin(), y.end());
}

template <class T>
double dot(const std::vector<T>& a, const std::vector<T>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += double(a[i]) * b[i];
  return s;
}

TEST(Conv1d, ForwardMatchesDirectFormulaInFloatAndDouble) {
  for (const ConvCase& c : kCases) {
    const std::int64_t lout = mt::conv1d_out_length(c.length, c.kernel, c.stride, c.padding);
    const Shape sx{c.batch, c.in_ch, c.length}, sw{c.out_ch, c.in_ch, c.kernel}, sy{c.batch, c.out_ch, lout};
    const auto x = random_values<float>(sx.numel(), 1), w = random_values<float>(sw.numel(), 2),
               bias = random_values<float>(c.out_ch, 3);
    std::vector<float> y(sy.numel());
    mt::conv1d_forward<float>({y.data(), sy}, {x.data(), sx}, {w.data(), sw}, {bias.data(), Shape{c.out_ch}}, c.stride,
                              c.padding);
    const auto ref = conv_direct(c, x, w, bias, lout);
    for (std::size_t i = 0; i < y.size(); ++i) ASSERT_NEAR(y[i], ref[i], 1e-4) << i;
    const std::vector<double> xd(x.begin(), x.end()), wd(w.begin(), w.end()), bd(c.out_ch, 0.0);
    std::vector<double> yd(sy.numel());
    mt::conv1d_forward<double>({yd.data(), sy}, {xd.data(), sx}, {wd.data(), sw}, {}, c.stride, c.padding);
    const auto refd = conv_direct(c, xd, wd, bd, lout);
    for (std::size_t i = 0; i < yd.size(); ++i) ASSERT_NEAR(yd[i], refd[i], 1e-12) << i;
  }
}

// The backward kernels are checked as adjoints of the forward (exact identities of bilinear maps):
// <dy, conv(dx_probe, w)> = <conv_backward_x(dy), dx_probe>, and likewise for w and the bias.
TEST(Conv1d, BackwardIsTheAdjointOfForward) {
  for (const ConvCase& c : kCases) {
    const std::int64_t lout = mt::conv1d_out_length(c.length, c.kernel, c.stride, c.padding);
    const Shape sx{c.batch, c.in_ch, c.length}, sw{c.out_ch, c.in_ch, c.kernel}, sy{c.batch, c.out_ch, lout};
    const auto x = random_values<double>(sx.numel(), 4), w = random_values<double>(sw.numel(), 5),
               dy = random_values<double>(sy.numel(), 6), bias = random_values<double>(c.out_ch, 7);
    std::vector<double> dx(sx.numel(), 0.25), dw(sw.numel(), -0.5), db(c.out_ch, 1.0);
    mt::conv1d_backward<double>({dx.data(), sx}, {dw.data(), sw}, {db.data(), Shape{c.out_ch}}, {dy.data(), sy},
                                {x.data(), sx}, {w.data(), sw}, c.stride, c.padding);
    const std::vector<double> zero_bias(c.out_ch, 0.0);
    const double y_dot = dot(conv_direct(c, x, w, zero_bias, lout), dy);
    // conv is linear in x and in w separately: <conv(x, w), dy> = <x, dL/dx> = <w, dL/dw>.
    std::vector<double> gx(dx), gw(dw);
    for (auto& v : gx) v -= 0.25;
    for (auto& v : gw) v += 0.5;
    EXPECT_NEAR(dot(x, gx), y_dot, 1e-10);
    EXPECT_NEAR(dot(w, gw), y_dot, 1e-10);
    // Elementwise: each dx entry is the response to a unit input.
    for (std::int64_t probe = 0; probe < sx.numel(); probe += 7) {
      std::vector<double> e(sx.numel(), 0.0);
      e[probe] = 1.0;
      EXPECT_NEAR(gx[probe], dot(conv_direct(c, e, w, zero_bias, lout), dy), 1e-10);
    }
    for (int o = 0; o < c.out_ch; ++o) EXPECT_NEAR(db[o], 1.0 + dy_channel_sum(c, dy, o, lout), 1e-12);
  }
}

TEST(ConvTranspose1d, ForwardMatchesDirectFormula) {
  for (const ConvCase& c : kCases) {
    const std::int64_t lout = mt::conv_transpose1d_out_length(c.length, c.kernel, c.stride, c.padding);
    if (lout < 1) continue;
    const Shape sx{c.batch, c.in_ch, c.length}, sw{c.in_ch, c.out_ch, c.kernel}, sy{c.batch, c.out_ch, lout};
    const auto x = random_values<double>(sx.numel(), 8), w = random_values<double>(sw.numel(), 9),
               bias = random_values<double>(c.out_ch, 10);
    std::vector<double> y(sy.numel(), std::nan(""));
    mt::conv_transpose1d_forward<double>({y.data(), sy}, {x.data(), sx}, {w.data(), sw}, {bias.data(), Shape{c.out_ch}},
                                         c.stride, c.padding);
    const auto ref = conv_transpose_direct(c, x, w, bias, lout);
    for (std::size_t i = 0; i < y.size(); ++i) ASSERT_NEAR(y[i], ref[i], 1e-12) << i;
  }
}

TEST(ConvTranspose1d, UpsampleLengthDoubles) {
  EXPECT_EQ(mt::conv_transpose1d_out_length(6, 4, 2, 1), 12);
  EXPECT_EQ(mt::conv1d_out_length(12, 3, 2, 1), 6);
  EXPECT_EQ(mt::conv1d_out_length(16, 5, 1, 2), 16);
}

TEST(ConvTranspose1d, BackwardIsTheAdjointOfForward) {
  for (const ConvCase& c : kCases) {
    const std::int64_t lout = mt::conv_transpose1d_out_length(c.length, c.kernel, c.stride, c.padding);
    if (lout < 1) continue;
    const Shape sx{c.batch, c.in_ch, c.length}, sw{c.in_ch, c.out_ch, c.kernel}, sy{c.batch, c.out_ch, lout};
    const auto x = random_values<double>(sx.numel(), 11), w = random_values<double>(sw.numel(), 12),
               dy = random_values<double>(sy.numel(), 13);
    std::vector<double> dx(sx.numel(), 0.0), dw(sw.numel(), 0.0), db(c.out_ch, 0.0);
    mt::conv_transpose1d_backward<double>({dx.data(), sx}, {dw.data(), sw}, {db.data(), Shape{c.out_ch}},
                                          {dy.data(), sy}, {x.data(), sx}, {w.data(), sw}, c.stride, c.padding);
    const std::vector<double> zero_bias(c.out_ch, 0.0);
    const double y_dot = dot(conv_transpose_direct(c, x, w, zero_bias, lout), dy);
    EXPECT_NEAR(dot(x, dx), y_dot, 1e-10);
    EXPECT_NEAR(dot(w, dw), y_dot, 1e-10);
    for (std::int64_t probe = 0; probe < sw.numel(); probe += 5) {
      std::vector<double> e(sw.numel(), 0.0);
      e[probe] = 1.0;
      EXPECT_NEAR(dw[probe], dot(conv_transpose_direct(c, x, e, zero_bias, lout), dy), 1e-10);
    }
    for (int o = 0; o < c.out_ch; ++o) EXPECT_NEAR(db[o], dy_channel_sum(c, dy, o, lout), 1e-12);
  }
}

TEST(Conv1dDeathTest, ChannelMismatchNamesBothShapes) {
  std::vector<float> x(2 * 3 * 8), w(4 * 2 * 3), y(2 * 4 * 8);
  EXPECT_DEATH(mt::conv1d_forward<float>({y.data(), Shape{2, 4, 8}}, {x.data(), Shape{2, 3, 8}},
                                         {w.data(), Shape{4, 2, 3}}, {}, 1, 1),
               "conv1d_forward: input channels of x and w differ \\(x, w\\) \\(2, 3, 8\\) vs \\(4, 2, 3\\)");
}

// GroupNorm: forward against the definition, backward against central differences (float64).
TEST(GroupNorm, ForwardMatchesDefinition) {
  const int B = 2, C = 6, L = 5, G = 3;
  auto x = random_values<float>(B * C * L, 14);
  for (auto& v : x) v = 100.0f + v;  // a large mean: the two-pass variance must not cancel
  const auto gamma = random_values<float>(C, 15), beta = random_values<float>(C, 16);
  std::vector<float> y(B * C * L), mean(B * G), rstd(B * G);
  mt::group_norm_forward<float>({y.data(), Shape{B, C, L}}, {mean.data(), Shape{B, G}}, {rstd.data(), Shape{B, G}},
                                {x.data(), Shape{B, C, L}}, {gamma.data(), Shape{C}}, {beta.data(), Shape{C}}, G);
  const int cg = C / G;
  for (int b = 0; b < B; ++b)
    for (int g = 0; g < G; ++g) {
      double mu = 0, var = 0;
      for (int i = 0; i < cg * L; ++i) mu += x[(b * C + g * cg) * L + i];
      mu /= cg * L;
      for (int i = 0; i < cg * L; ++i) var += std::pow(x[(b * C + g * cg) * L + i] - mu, 2);
      var /= cg * L;
      EXPECT_NEAR(mean[b * G + g], mu, 1e-4);
      EXPECT_NEAR(rstd[b * G + g], 1 / std::sqrt(var + 1e-5), 1e-3);
      for (int c = g * cg; c < (g + 1) * cg; ++c)
        for (int l = 0; l < L; ++l) {
          const double want = (x[(b * C + c) * L + l] - mu) / std::sqrt(var + 1e-5) * gamma[c] + beta[c];
          EXPECT_NEAR(y[(b * C + c) * L + l], want, 2e-4);
        }
    }
}

TEST(GroupNorm, BackwardMatchesCentralDifferences) {
  const int B = 2, C = 4, L = 3, G = 2;
  const Shape sx{B, C, L};
  const auto x = random_values<double>(sx.numel(), 17), gamma = random_values<double>(C, 18),
             beta = random_values<double>(C, 19), dy = random_values<double>(sx.numel(), 20);
  auto loss = [&](const std::vector<double>& xx, const std::vector<double>& gg, const std::vector<double>& bb) {
    std::vector<double> y(sx.numel()), m(B * G), r(B * G);
    mt::group_norm_forward<double>({y.data(), sx}, {m.data(), Shape{B, G}}, {r.data(), Shape{B, G}}, {xx.data(), sx},
                                   {gg.data(), Shape{C}}, {bb.data(), Shape{C}}, G);
    return dot(y, dy);
  };
  std::vector<double> y(sx.numel()), m(B * G), r(B * G), dx(sx.numel(), 0.0), dg(C, 0.0), db(C, 0.0);
  mt::group_norm_forward<double>({y.data(), sx}, {m.data(), Shape{B, G}}, {r.data(), Shape{B, G}}, {x.data(), sx},
                                 {gamma.data(), Shape{C}}, {beta.data(), Shape{C}}, G);
  mt::group_norm_backward<double>({dx.data(), sx}, {dg.data(), Shape{C}}, {db.data(), Shape{C}}, {dy.data(), sx},
                                  {x.data(), sx}, {m.data(), Shape{B, G}}, {r.data(), Shape{B, G}},
                                  {gamma.data(), Shape{C}}, G);
  const double h = 1e-6;
  for (std::int64_t i = 0; i < sx.numel(); ++i) {
    auto xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    EXPECT_NEAR(dx[i], (loss(xp, gamma, beta) - loss(xm, gamma, beta)) / (2 * h), 1e-6);
  }
  for (int c = 0; c < C; ++c) {
    auto gp = gamma, gm = gamma, bp = beta, bm = beta;
    gp[c] += h;
    gm[c] -= h;
    bp[c] += h;
    bm[c] -= h;
    EXPECT_NEAR(dg[c], (loss(x, gp, beta) - loss(x, gm, beta)) / (2 * h), 1e-6);
    EXPECT_NEAR(db[c], (loss(x, gamma, bp) - loss(x, gamma, bm)) / (2 * h), 1e-6);
  }
}

}  // namespace
