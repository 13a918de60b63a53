#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>
import mimic.core;
import mimic.policies;

// Every expected value below is computed here from the formulas of docs/algorithms.md §6.2 in long
// double, independently of the scheduler's own tables.
using namespace mimic;
using policies::BetaSchedule;
using policies::DdpmVariant;

namespace {

using LD = long double;

std::vector<LD> ref_betas(BetaSchedule kind, int T) {
  std::vector<LD> b(static_cast<std::size_t>(T));
  for (int i = 0; i < T; ++i) {
    if (kind == BetaSchedule::linear) {
      b[i] = 1e-4L + (0.02L - 1e-4L) * i / (T - 1);
    } else {
      auto f = [](LD tau) {
        const LD c = std::cos((tau + 0.008L) / 1.008L * std::numbers::pi_v<LD> / 2);
        return c * c;
      };
      b[i] = std::min(1 - f(LD(i + 1) / T) / f(LD(i) / T), 0.999L);
    }
  }
  return b;
}

LD ref_abar(const std::vector<LD>& b, int t) {
  LD p = 1;
  for (int i = 0; i <= t; ++i) p *= 1 - b[i];
  return p;
}

std::vector<float> normals(std::size_t n, std::uint64_t seed, float scale = 1.0f) {
  core::Rng rng(seed);
  std::vector<float> v(n);
  rng.fill_normal(v);
  for (auto& x : v) x *= scale;
  return v;
}

}  // namespace

TEST(DiffusionSchedule, LinearBetasAndCumulativeProducts) {
  const auto s = policies::make_schedule(BetaSchedule::linear, 100);
  const auto ref = ref_betas(BetaSchedule::linear, 100);
  EXPECT_DOUBLE_EQ(s.betas.front(), 1e-4);
  EXPECT_DOUBLE_EQ(s.betas.back(), 0.02);
  for (int t = 0; t < 100; ++t) {
    EXPECT_NEAR(s.betas[t], static_cast<double>(ref[t]), 1e-15) << t;
    EXPECT_NEAR(s.alpha_bars[t], static_cast<double>(ref_abar(ref, t)), 1e-14) << t;
    EXPECT_FLOAT_EQ(s.sqrt_ab[t], static_cast<float>(std::sqrt(ref_abar(ref, t))));
  }
}

TEST(DiffusionSchedule, SquaredCosineCapsTheLastBeta) {
  const auto s = policies::make_schedule(BetaSchedule::squaredcos_cap_v2, 100, true);
  const auto ref = ref_betas(BetaSchedule::squaredcos_cap_v2, 100);
  for (int t = 0; t < 100; ++t) {
    EXPECT_NEAR(s.betas[t], static_cast<double>(ref[t]), 1e-13) << t;
    EXPECT_NEAR(s.alpha_bars[t], static_cast<double>(ref_abar(ref, t)), 1e-13) << t;
  }
  EXPECT_DOUBLE_EQ(s.betas[99], 0.999);  // ᾱ(1) = cos²(π/2) ≈ 0, so the cap binds
  EXPECT_LT(s.betas[0], 1e-3);
}

TEST(DiffusionSchedule, AddNoiseIsTheClosedForm) {
  const auto s = policies::make_schedule(BetaSchedule::linear, 100);
  const auto ref = ref_betas(BetaSchedule::linear, 100);
  const int per = 6;
  const std::vector<std::int32_t> t = {0, 37, 99};
  const auto x0 = normals(18, 1), eps = normals(18, 2);
  std::vector<float> out(18);
  policies::add_noise(s, out, x0, eps, t, per);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < per; ++j) {
      const LD ab = ref_abar(ref, t[i]);
      const LD want = std::sqrt(ab) * x0[i * per + j] + std::sqrt(1 - ab) * eps[i * per + j];
      EXPECT_NEAR(out[i * per + j], static_cast<double>(want), 2e-6);
    }
}

TEST(DiffusionSchedule, CourseStepMatchesFormulaA) {
  const auto s = policies::make_schedule(BetaSchedule::linear, 100);
  const auto ref = ref_betas(BetaSchedule::linear, 100);
  for (int t : {99, 50, 1, 0}) {
    auto x = normals(32, 10 + t), eps = normals(32, 20 + t), z = normals(32, 30 + t);
    const auto x_in = x;
    policies::ddpm_step(s, DdpmVariant::course, t, eps, x, z);
    const LD beta = ref[t], ab = ref_abar(ref, t);
    for (int i = 0; i < 32; ++i) {
      LD mu = (x_in[i] - beta / std::sqrt(1 - ab) * eps[i]) / std::sqrt(1 - beta);
      if (t > 0) mu += std::sqrt(beta) * z[i];
      EXPECT_NEAR(x[i], static_cast<double>(mu), 5e-6 * (1 + std::fabs(static_cast<double>(mu)))) << t;
    }
  }
}

TEST(DiffusionSchedule, DiffusersStepMatchesFormulaBWithClipping) {
  const auto s = policies::make_schedule(BetaSchedule::squaredcos_cap_v2, 100, true);
  const auto ref = ref_betas(BetaSchedule::squaredcos_cap_v2, 100);
  int clipped = 0;
  for (int t : {99, 70, 10, 0}) {
    auto x = normals(64, 40 + t, 2.0f), eps = normals(64, 50 + t), z = normals(64, 60 + t);
    const auto x_in = x;
    policies::ddpm_step(s, DdpmVariant::diffusers, t, eps, x, z);
    const LD ab = ref_abar(ref, t), ab_prev = t > 0 ? ref_abar(ref, t - 1) : 1;
    const LD bt = 1 - ab / ab_prev, at = ab / ab_prev;
    for (int i = 0; i < 64; ++i) {
      LD x0 = (x_in[i] - std::sqrt(1 - ab) * eps[i]) / std::sqrt(ab);
      if (std::fabs(x0) > 1) ++clipped;
      x0 = std::clamp(x0, -1.0L, 1.0L);
      LD mu = std::sqrt(ab_prev) * bt / (1 - ab) * x0 + std::sqrt(at) * (1 - ab_prev) / (1 - ab) * x_in[i];
      if (t > 0) mu += std::sqrt(std::max((1 - ab_prev) / (1 - ab) * bt, 1e-20L)) * z[i];
      EXPECT_NEAR(x[i], static_cast<double>(mu), 2e-5 * (1 + std::fabs(static_cast<double>(mu)))) << t << " " << i;
    }
  }
  EXPECT_GT(clipped, 10);  // the clamp was exercised
}

TEST(DiffusionSchedule, DdimLeadingTimesteps) {
  EXPECT_EQ(policies::ddim_timesteps(100, 10), (std::vector<int>{90, 80, 70, 60, 50, 40, 30, 20, 10, 0}));
  EXPECT_EQ(policies::ddim_timesteps(100, 3), (std::vector<int>{66, 33, 0}));
  const auto all = policies::ddim_timesteps(100, 100);
  ASSERT_EQ(all.size(), 100u);
  EXPECT_EQ(all.front(), 99);
  EXPECT_EQ(all.back(), 0);
}

TEST(DiffusionSchedule, DdimStepMatchesFormulaC) {
  const auto s = policies::make_schedule(BetaSchedule::squaredcos_cap_v2, 100, true);
  const auto ref = ref_betas(BetaSchedule::squaredcos_cap_v2, 100);
  for (auto [t, tp] : {std::pair{90, 80}, std::pair{10, 0}, std::pair{0, -1}}) {
    auto x = normals(48, 70 + t, 1.5f), eps = normals(48, 80 + t);
    const auto x_in = x;
    policies::ddim_step(policies::ddim_coefs(s, t, tp), true, eps, x);
    const LD ab = ref_abar(ref, t), abp = tp >= 0 ? ref_abar(ref, tp) : 1;
    for (int i = 0; i < 48; ++i) {
      const LD x0 = std::clamp((x_in[i] - std::sqrt(1 - ab) * eps[i]) / std::sqrt(ab), -1.0L, 1.0L);
      const LD e = (x_in[i] - std::sqrt(ab) * x0) / std::sqrt(1 - ab);
      const LD want = std::sqrt(abp) * x0 + std::sqrt(1 - abp) * e;
      EXPECT_NEAR(x[i], static_cast<double>(want), 3e-5 * (1 + std::fabs(static_cast<double>(want)))) << t;
    }
  }
}

TEST(DiffusionSchedule, DdimWithTheTrueNoiseRecoversTheSample) {
  // With the oracle ε̂ = (x_τ − √ᾱ_τ x₀)/√(1−ᾱ_τ), every DDIM step stays on the path
  // √ᾱ x₀ + √(1−ᾱ) ε, so the last step returns x₀ (both schedules, any K).
  for (auto kind : {BetaSchedule::linear, BetaSchedule::squaredcos_cap_v2}) {
    const auto s = policies::make_schedule(kind, 100, kind == BetaSchedule::squaredcos_cap_v2);
    for (int K : {10, 100}) {
      const auto plan = policies::make_plan(s, policies::SamplerKind::ddim, DdpmVariant::course, K);
      auto x0 = normals(20, 5, 0.5f);
      for (auto& v : x0) v = std::clamp(v, -0.95f, 0.95f);  // inside the clip range
      auto x = normals(20, 6);
      std::vector<float> eps(20);
      for (std::size_t k = 0; k < plan.timesteps.size(); ++k) {
        const int t = plan.timesteps[k];
        for (int i = 0; i < 20; ++i) eps[i] = (x[i] - s.sqrt_ab[t] * x0[i]) / s.sqrt_1mab[t];
        policies::plan_step(plan, static_cast<int>(k), eps, x, {});
      }
      for (int i = 0; i < 20; ++i) EXPECT_NEAR(x[i], x0[i], 2e-4) << K;
    }
  }
}

TEST(DiffusionSchedule, DdpmPlanRunsEveryStepAndSkipsNoiseAtZero) {
  const auto s = policies::make_schedule(BetaSchedule::linear, 100);
  const auto plan = policies::make_plan(s, policies::SamplerKind::ddpm, DdpmVariant::course);
  ASSERT_EQ(plan.timesteps.size(), 100u);
  EXPECT_EQ(plan.timesteps.front(), 99);
  EXPECT_EQ(plan.coefs.back().sigma, 0.0f);
  EXPECT_FLOAT_EQ(plan.coefs.front().sigma, static_cast<float>(std::sqrt(0.02)));
}

TEST(DiffusionSchedule, NamesRoundTrip) {
  EXPECT_EQ(*policies::parse_sampler("ddim"), policies::SamplerKind::ddim);
  EXPECT_FALSE(policies::parse_sampler("euler").has_value());
  EXPECT_EQ(*policies::parse_beta_schedule("squaredcos_cap_v2"), BetaSchedule::squaredcos_cap_v2);
}
