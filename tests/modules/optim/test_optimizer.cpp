#include <gtest/gtest.h>

#include <cmath>
#include <vector>
import mimic.core;
import mimic.nn;
import mimic.optim;

namespace {

using mimic::optim::Optimizer;

// Hand replay of torch.optim.Adam / AdamW in double, written from docs/algorithms.md §1.3 (not from the
// implementation): g ← g + wd·p (Adam), p ← p(1 − lr·wd) (AdamW), m, v, bias-corrected step.
struct AdamRef {
  double lr, b1 = 0.9, b2 = 0.999, eps = 1e-8, wd;
  bool decoupled;
  std::vector<double> p, m, v;
  int t = 0;
  void step(const std::vector<double>& grad, double lr_t) {
    ++t;
    for (size_t i = 0; i < p.size(); ++i) {
      double g = grad[i];
      if (decoupled)
        p[i] *= 1 - lr_t * wd;
      else
        g += wd * p[i];
      m[i] = b1 * m[i] + (1 - b1) * g;
      v[i] = b2 * v[i] + (1 - b2) * g * g;
      const double mhat = m[i] / (1 - std::pow(b1, t)), vhat = v[i] / (1 - std::pow(b2, t));
      p[i] -= lr_t * mhat / (std::sqrt(vhat) + eps);
    }
  }
};

void replay(const mimic::optim::OptimizerConfig& cfg, bool decoupled) {
  mimic::core::Rng rng(9);
  const size_t n = 37;
  std::vector<float> p(n), g(n);
  for (auto& x : p) x = float(rng.uniform(-1, 1));
  AdamRef ref{cfg.lr, cfg.beta1, cfg.beta2, cfg.eps, cfg.weight_decay, decoupled, {}, {}, {}, 0};
  ref.p.assign(p.begin(), p.end());
  ref.m.assign(n, 0);
  ref.v.assign(n, 0);
  Optimizer opt(n, cfg);
  for (int step = 0; step < 25; ++step) {
    for (auto& x : g) x = float(rng.uniform(-2, 2));
    if (step == 3) g[5] = 0;                                          // zero gradient: moments decay, p still moves
    const double lr_t = step == 7 ? 0.0 : cfg.lr * (1 + 0.1 * step);  // a scheduled lr, once 0
    opt.step(p, g, lr_t);
    ref.step(std::vector<double>(g.begin(), g.end()), lr_t);
    for (size_t i = 0; i < n; ++i) ASSERT_NEAR(p[i], ref.p[i], 2e-6 * (1 + std::abs(ref.p[i]))) << "step " << step;
  }
  EXPECT_EQ(opt.step_count(), 25);
  const auto st = opt.state();
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0].name, "exp_avg");
  EXPECT_EQ(st[1].name, "exp_avg_sq");
  for (size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(st[0].values[i], ref.m[i], 1e-5 * (1 + std::abs(ref.m[i])));
    EXPECT_NEAR(st[1].values[i], ref.v[i], 1e-5 * (1 + std::abs(ref.v[i])));
  }
}

TEST(Adam, ReplaysHandComputedSteps) { replay(mimic::optim::adam(1e-2), false); }
TEST(Adam, L2WeightDecayReplay) { replay(mimic::optim::adam(3e-3, 0.1), false); }
TEST(AdamW, DecoupledDecayReplay) { replay(mimic::optim::adamw(1e-2, 0.05), true); }
TEST(AdamW, DefaultsArePyTorchs) {
  const auto c = mimic::optim::adamw();
  EXPECT_EQ(c.weight_decay, 0.01);
  EXPECT_EQ(c.beta1, 0.9);
  EXPECT_EQ(c.beta2, 0.999);
  EXPECT_EQ(c.eps, 1e-8);
  EXPECT_EQ(mimic::optim::adam().weight_decay, 0.0);
}

TEST(Adam, FirstStepMovesEveryWeightByLr) {
  // With m̂ = g and v̂ = g², the first step is −lr·sign(g) (up to ε).
  std::vector<float> p = {1, 1, 1}, g = {0.5f, -3, 1e-3f};
  Optimizer opt(3, mimic::optim::adam(0.1));
  opt.step(p, g, 0.1);
  EXPECT_NEAR(p[0], 0.9, 1e-6);
  EXPECT_NEAR(p[1], 1.1, 1e-6);
  EXPECT_NEAR(p[2], 0.9, 1e-5);
}

TEST(Sgd, MomentumAndNesterovReplay) {
  for (bool nesterov : {false, true}) {
    auto cfg = mimic::optim::sgd(0.1, 0.9, 0.01);
    cfg.nesterov = nesterov;
    std::vector<float> p = {1.0f, -2.0f};
    std::vector<double> rp = {1.0, -2.0}, buf = {0, 0};
    Optimizer opt(2, cfg);
    for (int t = 0; t < 6; ++t) {
      std::vector<float> g = {0.3f * (t + 1), -0.2f};
      opt.step(p, g, 0.1);
      for (int i = 0; i < 2; ++i) {
        const double d = g[i] + 0.01 * rp[i];
        buf[i] = t == 0 ? d : 0.9 * buf[i] + d;
        rp[i] -= 0.1 * (nesterov ? d + 0.9 * buf[i] : buf[i]);
        ASSERT_NEAR(p[i], rp[i], 1e-5) << "nesterov " << nesterov << " step " << t;
      }
    }
    EXPECT_EQ(opt.state().at(0).name, "momentum_buffer");
  }
  Optimizer plain(1, mimic::optim::sgd(0.5));
  std::vector<float> p = {1}, g = {2};
  plain.step(p, g, 0.5);
  EXPECT_FLOAT_EQ(p[0], 0.0f);
  EXPECT_TRUE(plain.state().empty());
}

TEST(Optimizer, StateRoundTripResumesExactly) {
  mimic::core::Rng rng(4);
  std::vector<float> p(20), g(20);
  for (auto& x : p) x = float(rng.uniform(-1, 1));
  Optimizer a(20, mimic::optim::adamw(1e-3));
  for (int s = 0; s < 5; ++s) {
    for (auto& x : g) x = float(rng.normal());
    a.step(p, g, 1e-3);
  }
  // Export the state into plain buffers, restore into a fresh optimiser, continue both.
  Optimizer b(20, mimic::optim::adamw(1e-3));
  auto sa = a.state(), sb = b.state();
  for (size_t k = 0; k < sa.size(); ++k) std::copy(sa[k].values.begin(), sa[k].values.end(), sb[k].values.begin());
  b.set_step_count(a.step_count());
  std::vector<float> q = p;
  for (auto& x : g) x = float(rng.normal());
  a.step(p, g, 1e-3);
  b.step(q, g, 1e-3);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(p[i], q[i]);
}

TEST(Optimizer, StepsAParamSetSlabAndKeepsGapsZero) {
  mimic::nn::ParamSet ps;
  const auto a = ps.add("a", {3});
  const auto b = ps.add("b", {2});
  for (float& x : ps.grads()) x = 0;
  ps.grads(a)[0] = 1;
  ps.grads(b)[1] = -1;
  Optimizer opt(ps, mimic::optim::adamw(0.1));
  opt.step(ps);
  EXPECT_NEAR(ps.values(a)[0], -0.1, 1e-6);
  EXPECT_NEAR(ps.values(b)[1], 0.1, 1e-6);
  for (size_t i = 3; i < ps.info(b).offset; ++i) EXPECT_EQ(ps.values()[i], 0.0f);
}

TEST(OptimizerDeath, SizeMismatchNamesBothSizes) {
  Optimizer opt(4, mimic::optim::adam());
  std::vector<float> p(4), g(3);
  EXPECT_DEATH(opt.step(p, g, 1e-3), "params \\(4\\) and grads \\(3\\) must both have the optimiser's size 4");
}

TEST(ClipGradNorm, ScalesOnlyAboveTheThreshold) {
  std::vector<float> g = {3, 4};
  EXPECT_FLOAT_EQ(mimic::optim::clip_grad_norm(g, 10.0f), 5.0f);
  EXPECT_FLOAT_EQ(g[0], 3.0f);
  EXPECT_FLOAT_EQ(mimic::optim::clip_grad_norm(g, 1.0f), 5.0f);
  const double coef = 1.0 / (5.0 + 1e-6);
  EXPECT_NEAR(g[0], 3 * coef, 1e-7);
  EXPECT_NEAR(g[1], 4 * coef, 1e-7);
}

}  // namespace
