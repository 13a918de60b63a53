#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>
#include "test_support.hpp"
import mimic.core;
import mimic.nn;

namespace {

using mimic::nn::Activation;
using mimic::nn::Mlp;
using mimic::nn::MlpSpec;
using mimic::nn::ParamSet;

double act_d(Activation a, double x) {
  switch (a) {
    case Activation::none:
      return x;
    case Activation::relu:
      return x > 0 ? x : 0;
    case Activation::tanh:
      return std::tanh(x);
    case Activation::mish:
      return x * std::tanh(std::log1p(std::exp(x)));
  }
  return x;
}
double dact_d(Activation a, double x) {
  switch (a) {
    case Activation::none:
      return 1;
    case Activation::relu:
      return x > 0 ? 1 : 0;
    case Activation::tanh:
      return 1 - std::tanh(x) * std::tanh(x);
    case Activation::mish: {
      const double sp = std::log1p(std::exp(x)), t = std::tanh(sp), s = 1 / (1 + std::exp(-x));
      return t + x * (1 - t * t) * s;
    }
  }
  return 1;
}

// Independent double-precision reference: forward, then the backward of loss = Σ out·g.
struct Reference {
  std::vector<double> out;
  std::vector<std::vector<double>> dw, db;
};
Reference reference(const Mlp& m, const ParamSet& ps, const std::vector<float>& x, int B, const std::vector<float>& g) {
  const size_t L = m.layers.size();
  std::vector<std::vector<double>> pre(L), post(L + 1);
  post[0].assign(x.begin(), x.end());
  for (size_t l = 0; l < L; ++l) {
    const auto& ly = m.layers[l];
    auto w = ps.values(ly.weight);
    auto bias = ps.values(ly.bias);
    const Activation a = l + 1 == L ? m.spec.output_activation : m.spec.activation;
    pre[l].assign(size_t(B) * ly.out, 0);
    post[l + 1].assign(size_t(B) * ly.out, 0);
    for (int b = 0; b < B; ++b)
      for (int o = 0; o < ly.out; ++o) {
        double s = bias[o];
        for (int i = 0; i < ly.in; ++i) s += double(w[o * ly.in + i]) * post[l][b * ly.in + i];
        pre[l][b * ly.out + o] = s;
        post[l + 1][b * ly.out + o] = act_d(a, s);
      }
  }
  Reference r;
  r.out = post[L];
  r.dw.resize(L);
  r.db.resize(L);
  std::vector<double> d(g.begin(), g.end());
  for (size_t l = L; l-- > 0;) {
    const auto& ly = m.layers[l];
    auto w = ps.values(ly.weight);
    const Activation a = l + 1 == L ? m.spec.output_activation : m.spec.activation;
    for (int i = 0; i < B * ly.out; ++i) d[i] *= dact_d(a, pre[l][i]);
    r.dw[l].assign(size_t(ly.out) * ly.in, 0);
    r.db[l].assign(ly.out, 0);
    std::vector<double> dn(size_t(B) * ly.in, 0);
    for (int b = 0; b < B; ++b)
      for (int o = 0; o < ly.out; ++o) {
        const double dz = d[b * ly.out + o];
        r.db[l][o] += dz;
        for (int i = 0; i < ly.in; ++i) {
          r.dw[l][o * ly.in + i] += dz * post[l][b * ly.in + i];
          dn[b * ly.in + i] += dz * w[o * ly.in + i];
        }
      }
    d = dn;
  }
  return r;
}

std::vector<float> randv(size_t n, mimic::core::Rng& rng, double lo = -1, double hi = 1) {
  std::vector<float> v(n);
  for (auto& x : v) x = float(rng.uniform(lo, hi));
  return v;
}

using test_support::rel_err;

class MlpAgainstReference : public ::testing::TestWithParam<std::tuple<int, int, int, int, Activation, Activation>> {};

TEST_P(MlpAgainstReference, ForwardBackwardAndInferMatchDouble) {
  const auto [in, hidden, out, depth] =
      std::tuple{std::get<0>(GetParam()), std::get<1>(GetParam()), std::get<2>(GetParam()), std::get<3>(GetParam())};
  const Activation act = std::get<4>(GetParam()), out_act = std::get<5>(GetParam());
  ParamSet ps;
  const Mlp m = mimic::nn::add_mlp(ps, "trunk", {in, hidden, out, depth, act, out_act});
  mimic::core::Rng rng(11);
  mimic::nn::init_mlp(ps, m, rng);
  for (int B : {1, 3, 37}) {
    mimic::nn::MlpWorkspace ws(m, 64);
    const auto x = randv(size_t(B) * in, rng, -2, 2);
    const auto g = randv(size_t(B) * out, rng);
    const Reference r = reference(m, ps, x, B, g);
    const auto fr = mimic::nn::mlp_forward(m, ps, x, B, ws);
    EXPECT_TRUE(fr.finite);
    EXPECT_LT(rel_err(fr.output, r.out), 1e-5) << "forward, batch " << B;
    ps.zero_grad();
    mimic::nn::mlp_backward(m, ps, x, g, B, ws);
    for (size_t l = 0; l < m.layers.size(); ++l) {
      EXPECT_LT(rel_err(ps.grads(m.layers[l].weight), r.dw[l]), 1e-5) << "dW layer " << l << " batch " << B;
      EXPECT_LT(rel_err(ps.grads(m.layers[l].bias), r.db[l]), 1e-5) << "db layer " << l << " batch " << B;
    }
    // Gradients accumulate: a second backward doubles them.
    const std::vector<float> once(ps.grads().begin(), ps.grads().end());
    mimic::nn::mlp_backward(m, ps, x, g, B, ws);
    for (size_t i = 0; i < once.size(); ++i) ASSERT_NEAR(ps.grads()[i], 2 * once[i], 1e-5 * (std::abs(once[i]) + 1e-3));
    std::vector<float> y(size_t(B) * out);
    EXPECT_TRUE(mimic::nn::mlp_infer(m, ps, x, y, B, ws));
    EXPECT_LT(rel_err(y, r.out), 1e-5) << "infer, batch " << B;
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, MlpAgainstReference,
                         ::testing::Values(std::tuple{11, 256, 2, 2, Activation::relu, Activation::none},
                                           std::tuple{11, 128, 4, 2, Activation::relu, Activation::none},
                                           std::tuple{4, 64, 1, 2, Activation::tanh, Activation::none},
                                           std::tuple{5, 33, 10, 3, Activation::mish, Activation::tanh},
                                           std::tuple{35, 256, 4, 2, Activation::relu, Activation::tanh},
                                           std::tuple{7, 0, 3, 0, Activation::relu, Activation::none}));

TEST(Mlp, NonFiniteOutputIsFlagged) {
  ParamSet ps;
  const Mlp m = mimic::nn::add_mlp(ps, "trunk", {.in = 3, .hidden = 8, .out = 2, .depth = 2});
  mimic::core::Rng rng(2);
  mimic::nn::init_mlp(ps, m, rng);
  mimic::nn::MlpWorkspace ws(m, 4);
  std::vector<float> x = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
  EXPECT_TRUE(mimic::nn::mlp_forward(m, ps, x, 2, ws).finite);
  // A NaN input must not be hidden by ReLU.
  x[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(mimic::nn::mlp_forward(m, ps, x, 2, ws).finite);
  std::vector<float> y(4);
  EXPECT_FALSE(mimic::nn::mlp_infer(m, ps, x, y, 2, ws));
  // Overflow to Inf in a weight is flagged too.
  x[4] = 0.5f;
  ps.values(m.layers[2].weight)[0] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(mimic::nn::mlp_forward(m, ps, x, 2, ws).finite);
}

TEST(MlpDeath, ShapeMismatchNamesBothShapesAndTheOp) {
  ParamSet ps;
  const Mlp m = mimic::nn::add_mlp(ps, "trunk", {.in = 3, .hidden = 8, .out = 2, .depth = 2});
  mimic::nn::MlpWorkspace ws(m, 4);
  std::vector<float> x(7);
  EXPECT_DEATH(mimic::nn::mlp_forward(m, ps, x, 2, ws), "mlp_forward: x has 7 floats, expected \\(2 x 3\\)");
  std::vector<float> x6(6), y(3);
  EXPECT_DEATH(mimic::nn::mlp_infer(m, ps, x6, y, 2, ws), "mlp_infer: y has 3 floats, expected \\(2 x 2\\)");
  std::vector<float> x15(15);
  EXPECT_DEATH(mimic::nn::mlp_forward(m, ps, x15, 5, ws), "batch 5 outside \\[1, 4\\]");
}

TEST(Kernels, MseMatchesDefinitionAndGradient) {
  const std::vector<float> p = {1, 2, 3, 4}, t = {0.5f, 2, 5, 3};
  std::vector<float> d(4);
  const float loss = mimic::nn::mse_forward_backward(d.data(), p.data(), t.data(), 4);
  EXPECT_FLOAT_EQ(loss, (0.25f + 0 + 4 + 1) / 4);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(d[i], 2 * (p[i] - t[i]) / 4);
}

}  // namespace

TEST(Kernels, TransposeAllShapes) {
  mimic::core::Rng rng(6);
  for (auto [r, c] : {std::pair{1, 1}, {8, 8}, {11, 256}, {256, 11}, {17, 23}, {64, 40}}) {
    const int ld = mimic::nn::transpose_ld(r);
    std::vector<float> src(size_t(r) * c), dst(size_t(ld) * c);
    for (auto& x : src) x = float(rng.uniform());
    mimic::nn::transpose(dst.data(), ld, src.data(), r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) ASSERT_EQ(dst[size_t(j) * ld + i], src[size_t(i) * c + j]) << r << "x" << c;
  }
}

TEST(Kernels, LinearForwardFastPathMatchesGeneric) {
  mimic::core::Rng rng(7);
  for (int B : {1, 15, 16, 33, 64}) {
    const int in = 37, out = 48;
    std::vector<float> x(size_t(B) * in), w(size_t(out) * in), bias(out), wt(size_t(mimic::nn::transpose_ld(out)) * in),
        y0(size_t(B) * out), y1(size_t(B) * out);
    for (auto* v : {&x, &w, &bias})
      for (auto& e : *v) e = float(rng.uniform(-1, 1));
    mimic::nn::linear_forward(y0.data(), x.data(), w.data(), bias.data(), B, in, out);
    mimic::nn::linear_forward(y1.data(), x.data(), w.data(), bias.data(), B, in, out, wt.data());
    EXPECT_LT(rel_err(y1, y0), 1e-6) << B;
  }
}

TEST(Kernels, LinearForwardRowsMatchesGeneric) {
  mimic::core::Rng rng(8);
  for (auto [B, in, out] : {std::tuple{1, 11, 256}, {1, 256, 256}, {3, 256, 2}, {2, 5, 13}, {1, 17, 9}, {4, 33, 40}}) {
    std::vector<float> x(size_t(B) * in), w(size_t(out) * in), bias(out), y0(size_t(B) * out), y1(size_t(B) * out);
    for (auto* v : {&x, &w, &bias})
      for (auto& e : *v) e = float(rng.uniform(-1, 1));
    for (bool relu : {false, true}) {
      mimic::nn::linear_forward(y0.data(), x.data(), w.data(), bias.data(), B, in, out);
      if (relu) mimic::nn::activation_forward(Activation::relu, y0.data(), y0.data(), B * out);
      mimic::nn::linear_forward_rows(y1.data(), x.data(), w.data(), bias.data(), B, in, out, relu);
      EXPECT_LT(rel_err(y1, y0), 1e-6) << B << " " << in << " " << out;
    }
  }
}

TEST(Kernels, LinearForwardRowsSpecialisedWidths) {
  mimic::core::Rng rng(9);
  for (auto [B, in, out] : {std::tuple{1, 64, 24}, {2, 128, 19}, {1, 256, 256}, {3, 256, 7}}) {
    std::vector<float> x(size_t(B) * in), w(size_t(out) * in), bias(out), y0(size_t(B) * out), y1(size_t(B) * out);
    for (auto* v : {&x, &w, &bias})
      for (auto& e : *v) e = float(rng.uniform(-1, 1));
    mimic::nn::linear_forward(y0.data(), x.data(), w.data(), bias.data(), B, in, out);
    mimic::nn::activation_forward(Activation::relu, y0.data(), y0.data(), B * out);
    mimic::nn::linear_forward_rows(y1.data(), x.data(), w.data(), bias.data(), B, in, out, true);
    EXPECT_LT(rel_err(y1, y0), 1e-6) << B << " " << in << " " << out;
  }
}
