#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <vector>
#include "test_support.hpp"
import mimic.core;
import mimic.tensor;
import mimic.autodiff;
import mimic.nn;
import mimic.dist;

namespace {

using mimic::autodiff::Tape;
using mimic::nn::Activation;
using mimic::tensor::Shape;
using mimic::tensor::View;

using test_support::rel_err;

class FastPathVsTape : public ::testing::TestWithParam<std::tuple<int, int, int, int, Activation, Activation, int>> {};

// The fused kernels (mlp_forward / mlp_backward / mlp_infer) and the tape (nn::mlp + backward)
// compute the same outputs and parameter gradients to 1e-5 relative on random inputs.
TEST_P(FastPathVsTape, OutputsAndGradientsAgree) {
  const auto [in, hidden, out, depth, act, out_act, B] = GetParam();
  mimic::nn::ParamSet ps;
  const auto m = mimic::nn::add_mlp(ps, "trunk", {in, hidden, out, depth, act, out_act});
  mimic::core::Rng rng(100 + B);
  mimic::nn::init_mlp(ps, m, rng);
  std::vector<float> x(size_t(B) * in), g(size_t(B) * out);
  for (auto& v : x) v = float(rng.uniform(-2, 2));
  for (auto& v : g) v = float(rng.uniform(-1, 1));

  mimic::nn::MlpWorkspace ws(m, B);
  const auto fr = mimic::nn::mlp_forward(m, ps, x, B, ws);
  const std::vector<float> fast_out(fr.output.begin(), fr.output.end());
  ps.zero_grad();
  mimic::nn::mlp_backward(m, ps, x, g, B, ws);
  const std::vector<float> fast_grad(ps.grads().begin(), ps.grads().end());
  std::vector<float> infer(size_t(B) * out);
  ASSERT_TRUE(mimic::nn::mlp_infer(m, ps, x, infer, B, ws));

  ps.zero_grad();
  Tape tape;
  auto xv = tape.input(View<const float>(x.data(), Shape{B, in}));
  auto y = mimic::nn::mlp(tape, ps, m, xv);
  ASSERT_TRUE(tape.finite(y));
  // loss = Σ y·g, so dloss/dy = g, the same upstream gradient the fused backward got.
  auto loss = tape.sum_all(tape.mul(y, tape.input(View<const float>(g.data(), Shape{B, out}))));
  tape.backward(loss);
  const auto tv = tape.value(y).span();
  EXPECT_LT(rel_err(fast_out, tv), 1e-5);
  EXPECT_LT(rel_err(infer, tv), 1e-5);
  for (const auto& info : ps.infos()) {
    const auto fg = std::vector<float>(fast_grad.begin() + info.offset, fast_grad.begin() + info.offset + info.size);
    const auto tg = ps.grads(*ps.find(info.name));
    EXPECT_LT(rel_err(fg, tg), 1e-5) << info.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, FastPathVsTape,
                         ::testing::Values(std::tuple{11, 256, 2, 2, Activation::relu, Activation::none, 32},
                                           std::tuple{11, 256, 2, 2, Activation::relu, Activation::none, 1},
                                           std::tuple{11, 128, 4, 2, Activation::relu, Activation::none, 7},
                                           std::tuple{4, 64, 1, 2, Activation::tanh, Activation::none, 64},
                                           std::tuple{6, 40, 3, 3, Activation::mish, Activation::tanh, 5},
                                           std::tuple{3, 0, 2, 0, Activation::relu, Activation::none, 9}));

TEST(FastPathVsTape, GaussianNllTrainStepAgrees) {
  const int B = 16, A = 2;
  mimic::nn::ParamSet ps;
  const auto m = mimic::nn::add_mlp(ps, "trunk", {.in = 11, .hidden = 64, .out = 2 * A, .depth = 2});
  mimic::core::Rng rng(5);
  mimic::nn::init_mlp(ps, m, rng);
  // Push some log-stds outside the clamp so its gradient mask matters.
  for (int i = 0; i < 64; ++i) ps.values(m.layers[2].weight)[2 * 64 + i] *= 40.0f;
  std::vector<float> x(B * 11), a(B * A), d(B * 2 * A);
  for (auto& v : x) v = float(rng.uniform(-1, 1));
  for (auto& v : a) v = float(rng.uniform(-1, 1));
  mimic::nn::MlpWorkspace ws(m, B);
  ps.zero_grad();
  const auto fr = mimic::nn::mlp_forward(m, ps, x, B, ws);
  const float fast_loss = mimic::dist::gaussian_nll_forward_backward(d, fr.output, a, B, A, {});
  mimic::nn::mlp_backward(m, ps, x, d, B, ws);
  const std::vector<float> fast_grad(ps.grads().begin(), ps.grads().end());
  ps.zero_grad();
  Tape tape;
  auto out = mimic::nn::mlp(tape, ps, m, tape.input(View<const float>(x.data(), Shape{B, 11})));
  auto loss = mimic::dist::gaussian_nll(tape, out, tape.input(View<const float>(a.data(), Shape{B, A})), {});
  tape.backward(loss);
  EXPECT_NEAR(tape.item(loss), fast_loss, 1e-5 * std::abs(fast_loss));
  EXPECT_LT(rel_err(fast_grad, ps.grads()), 1e-5);
  // And the tape's log_prob / entropy agree with the raw-span versions.
  tape.rewind();
  auto o2 = tape.input(View<const float>(fr.output.data(), Shape{B, 2 * A}));
  auto lp = mimic::dist::gaussian_log_prob(tape, tape.input(View<const float>(a.data(), Shape{B, A})),
                                           tape.slice(o2, 1, 0, A), tape.slice(o2, 1, A, A), {});
  auto ent = mimic::dist::gaussian_entropy(tape, tape.slice(o2, 1, A, A), {});
  std::vector<float> lp_raw(B), ent_raw(B);
  const auto g = mimic::dist::split_mean_log_std(fr.output, B, A);
  mimic::dist::gaussian_log_prob(lp_raw, g, a, {});
  mimic::dist::gaussian_entropy(ent_raw, g, {});
  EXPECT_LT(rel_err(tape.value(lp).span(), lp_raw), 1e-5);
  EXPECT_LT(rel_err(tape.value(ent).span(), ent_raw), 1e-5);
}

TEST(TapeDist, CategoricalMatchesRawSpans) {
  const int B = 4, K = 6;
  mimic::core::Rng rng(2);
  std::vector<float> logits(B * K);
  for (auto& v : logits) v = float(rng.uniform(-3, 3));
  const std::vector<std::int64_t> cls = {0, 5, 2, 3};
  const std::vector<int> cls32(cls.begin(), cls.end());
  Tape tape;
  auto lv = tape.input(View<const float>(logits.data(), Shape{B, K}));
  auto lp = mimic::dist::categorical_log_prob(tape, lv, cls);
  auto ent = mimic::dist::categorical_entropy(tape, lv);
  std::vector<float> lp_raw(B), ent_raw(B);
  mimic::dist::categorical_log_prob(lp_raw, logits, cls32, B, K);
  mimic::dist::categorical_entropy(ent_raw, logits, B, K);
  EXPECT_LT(rel_err(tape.value(lp).span(), lp_raw), 1e-5);
  EXPECT_LT(rel_err(tape.value(ent).span(), ent_raw), 1e-5);
}

TEST(Layers, ConvGroupNormShapesNamesAndInit) {
  mimic::nn::ParamSet ps;
  const auto c = mimic::nn::add_conv1d(ps, "down.0", 2, 8, 5, 1, 2);
  const auto gn = mimic::nn::add_group_norm(ps, "down.1", 4, 8);
  const auto up = mimic::nn::add_conv_transpose1d(ps, "up.0", 8, 8, 4, 2, 1);
  EXPECT_EQ(ps.info(c.weight).shape, (std::vector<int>{8, 2, 5}));
  EXPECT_EQ(ps.info(up.weight).shape, (std::vector<int>{8, 8, 4}));
  EXPECT_EQ(ps.infos()[2].name, "down.1.weight");
  mimic::core::Rng rng(1);
  mimic::nn::init_conv1d(ps, c.weight, c.bias, rng);
  mimic::nn::init_group_norm(ps, gn.weight, gn.bias);
  mimic::nn::init_conv_transpose1d(ps, up.weight, up.bias, rng);
  std::vector<float> x(3 * 2 * 12);
  for (auto& v : x) v = float(rng.normal());
  Tape tape;
  auto h = mimic::nn::conv1d(tape, ps, c, tape.input(View<const float>(x.data(), Shape{3, 2, 12})));
  h = tape.mish(mimic::nn::group_norm(tape, ps, gn, h));
  auto y = mimic::nn::conv_transpose1d(tape, ps, up, h);
  EXPECT_EQ(tape.shape(y)[0], 3);
  EXPECT_EQ(tape.shape(y)[1], 8);
  EXPECT_EQ(tape.shape(y)[2], 24);  // (12 − 1)·2 − 2 + 4
  // GroupNorm output (before Mish) has zero mean per group: check through a fresh tape.
  tape.rewind();
  auto z = mimic::nn::group_norm(
      tape, ps, gn, mimic::nn::conv1d(tape, ps, c, tape.input(View<const float>(x.data(), Shape{3, 2, 12}))));
  const auto zv = tape.value(z).span();
  for (int b = 0; b < 3; ++b)
    for (int g = 0; g < 4; ++g) {
      double s = 0;
      for (int ch = 2 * g; ch < 2 * g + 2; ++ch)
        for (int t = 0; t < 12; ++t) s += zv[(b * 8 + ch) * 12 + t];
      EXPECT_NEAR(s / 24, 0.0, 1e-5);
    }
  auto loss = tape.sum_all(tape.square(z));
  tape.backward(loss);
  double gsum = 0;
  for (float v : ps.grads(c.weight)) gsum += std::abs(v);
  EXPECT_GT(gsum, 0.0);  // gradients reach the conv weights through the tape
}

TEST(Layers, SinusoidalEmbeddingFormula) {
  const std::vector<float> t = {0.0f, 1.0f, 37.0f, 99.0f};
  const int dim = 16, half = 8;
  std::vector<float> e(t.size() * dim);
  mimic::nn::sinusoidal_embedding(e, t, dim);
  for (size_t b = 0; b < t.size(); ++b)
    for (int i = 0; i < half; ++i) {
      const double f = std::exp(-i * std::log(10000.0) / (half - 1));
      EXPECT_NEAR(e[b * dim + i], std::sin(t[b] * f), 2e-5) << b << " " << i;
      EXPECT_NEAR(e[b * dim + half + i], std::cos(t[b] * f), 2e-5) << b << " " << i;
    }
  EXPECT_DEATH(mimic::nn::sinusoidal_embedding(e, t, 15), "dim 15 must be even");
}

}  // namespace
