#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <span>
#include <vector>
import mimic.core;
import mimic.nn;
import mimic.policies;

using namespace mimic;
using policies::ActMode;
using policies::PolicyKind;
using policies::PolicySpec;

namespace {

PolicySpec small_spec(PolicyKind kind) {
  PolicySpec s;
  s.kind = kind;
  s.obs_dim = 3;
  s.act_dim = 2;
  s.hidden_dim = 8;
  s.hidden_depth = 2;
  if (kind == PolicyKind::autoregressive) {
    s.low = {-1.0f, -0.5f};
    s.high = {1.0f, 0.7f};
  }
  return s;
}

std::unique_ptr<policies::Policy> build(const PolicySpec& s, std::uint64_t seed = 3) {
  auto p = policies::make_policy(s);
  EXPECT_TRUE(p);
  core::Rng rng(seed);
  (*p)->init(rng);
  return std::move(*p);
}

void random_batch(int n, const PolicySpec& s, std::vector<float>& obs, std::vector<float>& act, std::uint64_t seed) {
  core::Rng rng(seed);
  obs.resize(n * s.obs_dim);
  act.resize(n * s.act_dim);
  for (auto& v : obs) v = static_cast<float>(rng.uniform(-1, 1));
  for (auto& v : act) v = static_cast<float>(rng.uniform(-0.4, 0.4));
}

// Central finite differences of loss_backward's loss against its analytic gradient, on a few
// parameters of every layer. float32 network: tolerances are loose but still catch a wrong term.
void check_gradient(policies::Policy& p, const std::vector<float>& obs, const std::vector<float>& act, int n,
                    const std::vector<float>& weights) {
  auto& ps = p.params();
  ps.zero_grad();
  const double loss = p.loss_backward(obs, act, n, weights);
  ASSERT_TRUE(std::isfinite(loss));
  std::vector<float> grad(ps.grads().begin(), ps.grads().end());
  int checked = 0, mismatched = 0;
  for (const auto& info : ps.infos()) {
    for (std::size_t k = 0; k < info.size; k += std::max<std::size_t>(1, info.size / 5)) {
      const std::size_t i = info.offset + k;
      const float saved = ps.values()[i];
      const float h = 2e-3f;
      ps.values()[i] = saved + h;
      ps.zero_grad();
      const double up = p.loss_backward(obs, act, n, weights);
      ps.values()[i] = saved - h;
      ps.zero_grad();
      const double down = p.loss_backward(obs, act, n, weights);
      ps.values()[i] = saved;
      const double fd = (up - down) / (2 * h);
      // A ReLU kink inside [x - h, x + h] spoils an occasional difference; a wrong term spoils most.
      if (std::fabs(grad[i] - fd) > 1e-3 + 3e-2 * std::fabs(fd)) {
        ++mismatched;
        ADD_FAILURE() << info.name << "[" << k << "] analytic " << grad[i] << " fd " << fd;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
  EXPECT_LE(mismatched, checked / 10) << mismatched << " of " << checked << " gradients differ";
}

}  // namespace

TEST(Policies, ParameterNamesAndCountsMatchTheHandouts) {
  PolicySpec g;
  g.kind = PolicyKind::gaussian;
  g.obs_dim = 11;
  g.act_dim = 2;
  auto p = build(g);
  EXPECT_EQ(p->params().num_elements(), 18564u);  // docs/algorithms.md §1.1, 579 PolicyGaussian Reacher
  ASSERT_TRUE(p->params().find("trunk.4.bias"));
  PolicySpec m = g;
  m.kind = PolicyKind::mlp;
  EXPECT_EQ(build(m)->params().num_elements(), 18306u);  // 571 BCPolicy
  PolicySpec ar;
  ar.kind = PolicyKind::autoregressive;
  ar.obs_dim = 4;
  ar.act_dim = 2;
  ar.low = {-1.1f, -1.1f};
  ar.high = {1.1f, 1.1f};
  auto arp = build(ar);
  EXPECT_EQ(arp->params().num_elements(), 37012u);  // 579 autoregressive PointMaze
  EXPECT_TRUE(arp->params().find("trunks.1.0.weight"));
  EXPECT_EQ(arp->params().info(*arp->params().find("trunks.1.0.weight")).shape, (std::vector<int>{128, 5}));
}

TEST(Policies, GaussianNllGradientMatchesFiniteDifferences) {
  auto s = small_spec(PolicyKind::gaussian);
  auto p = build(s);
  std::vector<float> obs, act;
  random_batch(7, s, obs, act, 11);
  check_gradient(*p, obs, act, 7, {});
}

TEST(Policies, GaussianWeightedPolicyGradientMatchesFiniteDifferences) {
  for (bool clamp : {false, true}) {
    auto s = small_spec(PolicyKind::gaussian);
    s.gaussian.clamp_log_std = clamp;
    s.gaussian.std_eps = clamp ? 1e-8f : 0.0f;
    auto p = build(s);
    std::vector<float> obs, act;
    random_batch(7, s, obs, act, 11);
    std::vector<float> w = {1.0f, -0.5f, 2.0f, 0.25f, -1.5f, 0.75f, 1.0f};
    check_gradient(*p, obs, act, 7, w);
  }
}

TEST(Policies, WeightedLossWithUnitWeightsEqualsNll) {
  auto s = small_spec(PolicyKind::gaussian);
  auto p = build(s);
  std::vector<float> obs, act;
  random_batch(5, s, obs, act, 13);
  p->params().zero_grad();
  const double nll = p->loss_backward(obs, act, 5, {});
  std::vector<float> g1(p->params().grads().begin(), p->params().grads().end());
  p->params().zero_grad();
  const double w = p->loss_backward(obs, act, 5, std::vector<float>(5, 1.0f));
  EXPECT_NEAR(nll, w, 1e-5 * std::fabs(nll) + 1e-6);
  for (std::size_t i = 0; i < g1.size(); ++i) EXPECT_NEAR(g1[i], p->params().grads()[i], 1e-5);
  std::vector<float> lp(5);
  p->log_prob(obs, act, 5, lp);
  double mean = 0;
  for (float v : lp) mean += v;
  EXPECT_NEAR(-mean / 5, nll, 1e-5 * std::fabs(nll) + 1e-6);
}

TEST(Policies, MlpMseGradientAndReductions) {
  auto s = small_spec(PolicyKind::mlp);
  auto p = build(s);
  std::vector<float> obs, act;
  random_batch(9, s, obs, act, 14);
  check_gradient(*p, obs, act, 9, {});
  p->params().zero_grad();
  const double mean_all = p->loss_backward(obs, act, 9, {});
  s.mse_reduction = policies::MseReduction::sum_dims_mean_batch;
  auto q = build(s);
  q->params().zero_grad();
  EXPECT_NEAR(q->loss_backward(obs, act, 9, {}), 2 * mean_all, 1e-6);
}

TEST(Policies, BatchedSamplingEqualsRowByRow) {
  for (auto kind : {PolicyKind::gaussian, PolicyKind::autoregressive, PolicyKind::mlp}) {
    auto s = small_spec(kind);
    auto p = build(s);
    const int n = 5;
    std::vector<double> obs(n * s.obs_dim);
    core::Rng r(5);
    for (auto& v : obs) v = r.uniform(-1, 1);
    std::vector<core::Rng> rngs;
    for (int i = 0; i < n; ++i) rngs.push_back(core::Rng(77).split(i));
    std::vector<double> batched(n * s.act_dim), single(s.act_dim);
    p->act(obs, n, batched, ActMode::sample, rngs);
    for (int i = 0; i < n; ++i) {
      std::vector<core::Rng> one = {core::Rng(77).split(i)};
      p->act(std::span<const double>(obs).subspan(i * s.obs_dim, s.obs_dim), 1, single, ActMode::sample, one);
      // Same draws; the values may differ in the last float bits because a batch of one takes the
      // GEMM's matrix-vector path (another summation order).
      for (int d = 0; d < s.act_dim; ++d) EXPECT_NEAR(batched[i * s.act_dim + d], single[d], 1e-5) << i;
    }
  }
}

TEST(Policies, DeterministicGaussianActsWithTheMean) {
  auto s = small_spec(PolicyKind::gaussian);
  auto p = build(s);
  std::vector<double> obs = {0.1, -0.2, 0.3};
  std::vector<double> a1(2), a2(2);
  p->act(obs, 1, a1, ActMode::deterministic, {});
  p->act(obs, 1, a2, ActMode::deterministic, {});
  EXPECT_EQ(a1, a2);
  // The mean maximises the density: nudging it lowers log_prob.
  std::vector<float> o(obs.begin(), obs.end());
  std::vector<float> at_mean = {static_cast<float>(a1[0]), static_cast<float>(a1[1])};
  std::vector<float> off = {at_mean[0] + 0.05f, at_mean[1]};
  float lp_mean = 0, lp_off = 0;
  p->log_prob(o, at_mean, 1, std::span<float>(&lp_mean, 1));
  p->log_prob(o, off, 1, std::span<float>(&lp_off, 1));
  EXPECT_GT(lp_mean, lp_off);
}

TEST(Policies, NormalisationIsAppliedInsideAndSurvivesTheSpec) {
  auto s = small_spec(PolicyKind::mlp);
  std::vector<float> rows = {1, 2, 3, 3, 6, 9};
  s.obs_norm = policies::fit_normalizer(rows, 3);
  EXPECT_FLOAT_EQ(s.obs_norm.mean[1], 4.0f);
  EXPECT_NEAR(s.obs_norm.std[1], 2.0f, 1e-6);  // population std
  auto p = build(s);
  PolicySpec plain = s;
  plain.obs_norm = {};
  auto q = build(plain);
  q->params().copy_values_from(p->params());
  std::vector<double> raw = {3, 6, 9}, normed = {1, 1, 1};
  std::vector<double> a(2), b(2);
  p->act(raw, 1, a, ActMode::deterministic, {});
  q->act(normed, 1, b, ActMode::deterministic, {});
  EXPECT_NEAR(a[0], b[0], 1e-6);
  EXPECT_NEAR(a[1], b[1], 1e-6);
}

TEST(Policies, SpecJsonRoundTrip) {
  for (auto kind : {PolicyKind::gaussian, PolicyKind::autoregressive, PolicyKind::mlp}) {
    auto s = small_spec(kind);
    s.gaussian.clamp_log_std = false;
    s.condition = policies::ArCondition::raw;
    auto back = policies::spec_from_json(policies::spec_to_json(s));
    ASSERT_TRUE(back);
    EXPECT_EQ(policies::spec_to_json(*back), policies::spec_to_json(s));
  }
  EXPECT_FALSE(policies::spec_from_json("{\"kind\": \"tree\"}"));
  EXPECT_EQ(policies::describe(small_spec(PolicyKind::gaussian)), "gaussian mlp(3, 8, 4, 2)");
}

TEST(Policies, NonFiniteForwardReturnsNan) {
  auto s = small_spec(PolicyKind::gaussian);
  auto p = build(s);
  p->params().values()[0] = std::nanf("");
  std::vector<float> obs, act;
  random_batch(4, s, obs, act, 1);
  p->params().zero_grad();
  EXPECT_TRUE(std::isnan(p->loss_backward(obs, act, 4, {})));
}

TEST(Policies, SaveLoadRoundTripKeepsWeightsStatsAndBehaviour) {
  for (auto kind : {PolicyKind::gaussian, PolicyKind::autoregressive, PolicyKind::mlp}) {
    auto s = small_spec(kind);
    std::vector<float> rows = {1, 2, 3, 3, 6, 10};
    s.obs_norm = policies::fit_normalizer(rows, 3);
    auto p = build(s, 21);
    const std::string path = std::string(MIMIC_BINARY_DIR) + "/policy_roundtrip.ckpt";
    ASSERT_TRUE(policies::save_policy(path, *p, {{"algo", "bc"}}));
    auto q = policies::load_policy(path);
    ASSERT_TRUE(q) << q.error().describe();
    EXPECT_EQ((*q)->params().hash(), p->params().hash());
    EXPECT_EQ(policies::spec_to_json((*q)->spec()), policies::spec_to_json(p->spec()));
    std::vector<double> obs = {0.5, 1.5, -2.0};
    std::vector<double> a(2), b(2);
    std::vector<core::Rng> r1 = {core::Rng(4)}, r2 = {core::Rng(4)};
    p->act(obs, 1, a, ActMode::sample, r1);
    (*q)->act(obs, 1, b, ActMode::sample, r2);
    EXPECT_EQ(a, b);
  }
  auto missing = policies::load_policy("no/such/policy.ckpt");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().describe().find("no/such/policy.ckpt"), std::string::npos);
}
