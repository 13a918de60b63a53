#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>
import mimic.core;
import mimic.policies;
import mimic.learners.diffusion;

// Windowing (docs/algorithms.md §6.5) on episodes whose values encode their time index, so every window
// position can be checked against the index rule it must follow.
using namespace mimic;
namespace ld = mimic::learners::diffusion;

namespace {

// obs row t = (t, 100 + t), action row t = (1000 + t).
ld::Demo ramp(int length, bool final_obs) {
  ld::Demo d;
  d.length = length;
  for (int t = 0; t < length + (final_obs ? 1 : 0); ++t) {
    d.obs.push_back(static_cast<float>(t));
    d.obs.push_back(static_cast<float>(100 + t));
  }
  for (int t = 0; t < length; ++t) d.actions.push_back(static_cast<float>(1000 + t));
  return d;
}

}  // namespace

TEST(DiffusionChunks, CourseWindowsRepeatTheEdges) {
  const int L = 20, To = 4, Tp = 12, Ta = 8;
  const std::vector<ld::Demo> demos = {ramp(L, false)};
  const auto w = ld::make_windows(demos, ld::Windowing::course, 2, 1, To, Tp, Ta);
  ASSERT_EQ(w.n, L - 1);  // idx = −3 … L − 5
  for (std::int64_t i = 0; i < w.n; ++i) {
    const int idx = static_cast<int>(i) - (To - 1);
    for (int k = 0; k < To; ++k) {
      const int t = std::clamp(idx + k, 0, L - 1);
      EXPECT_EQ(w.obs[(i * To + k) * 2], static_cast<float>(t));
      EXPECT_EQ(w.obs[(i * To + k) * 2 + 1], static_cast<float>(100 + t));
    }
    for (int k = 0; k < Tp; ++k)
      EXPECT_EQ(w.actions[i * Tp + k], static_cast<float>(1000 + std::clamp(idx + k, 0, L - 1)));
  }
  // The first action of the episode lands at window position T_o − 1 of the first window.
  EXPECT_EQ(w.actions[To - 1], 1000.0f);
  EXPECT_EQ(w.actions[0], 1000.0f);
}

TEST(DiffusionChunks, ManiskillWindowsPrependAndPadWithTheAction) {
  const int L = 30, To = 2, Tp = 16, Ta = 8;
  const std::vector<ld::Demo> demos = {ramp(L, true), ramp(L, true)};
  const std::vector<float> pad = {-7.0f};
  const auto w = ld::make_windows(demos, ld::Windowing::maniskill, 2, 1, To, Tp, Ta, pad);
  ASSERT_EQ(w.n, 2 * (L - 1));  // s = −1 … L − 3 per trajectory
  for (std::int64_t i = 0; i < L - 1; ++i) {
    const int s = static_cast<int>(i) - 1;
    for (int k = 0; k < To; ++k) EXPECT_EQ(w.obs[(i * To + k) * 2], static_cast<float>(std::max(s + k, 0)));
    for (int k = 0; k < Tp; ++k) {
      const int t = s + k;
      const float want = t < 0 ? 1000.0f : t < L ? static_cast<float>(1000 + t) : -7.0f;
      EXPECT_EQ(w.actions[i * Tp + k], want) << i << " " << k;
    }
  }
  // The final observation (index L) is never used.
  for (float v : w.obs) EXPECT_LT(v, 100.0f + L);
  for (std::int64_t i = 0; i < w.n; ++i) EXPECT_LT(w.obs[(i * To + 1) * 2], static_cast<float>(L));
  EXPECT_EQ(ld::window_count(L, ld::Windowing::maniskill, To, Tp, Ta), L - 1);
}

TEST(DiffusionChunks, RecipesMatchTheReferenceTables) {
  const auto c = ld::course_recipe();
  EXPECT_EQ(c.obs_horizon, 4);
  EXPECT_EQ(c.pred_horizon, 12);
  EXPECT_EQ(c.action_horizon, 8);
  EXPECT_EQ(c.schedule, policies::BetaSchedule::linear);
  EXPECT_FALSE(c.clip_sample);
  EXPECT_TRUE(c.minmax_normalize);
  EXPECT_DOUBLE_EQ(c.lr, 1e-4);
  EXPECT_DOUBLE_EQ(c.weight_decay, 1e-6);
  EXPECT_DOUBLE_EQ(c.beta1, 0.9);
  EXPECT_DOUBLE_EQ(c.warmup_fraction, 0.1);
  EXPECT_FALSE(c.drop_last);
  EXPECT_FALSE(c.ema);
  const auto m = ld::maniskill_recipe();
  EXPECT_EQ(m.obs_horizon, 2);
  EXPECT_EQ(m.pred_horizon, 16);
  EXPECT_EQ(m.schedule, policies::BetaSchedule::squaredcos_cap_v2);
  EXPECT_TRUE(m.clip_sample);
  EXPECT_DOUBLE_EQ(m.beta1, 0.95);
  EXPECT_EQ(m.warmup_steps, 500);
  EXPECT_TRUE(m.ema);
  EXPECT_TRUE(m.drop_last);
  EXPECT_TRUE(m.minmax_normalize);  // mimic deviation: observations are not in [−1, 1]
  EXPECT_FALSE(ld::recipe_by_name("ddim").has_value());
  EXPECT_EQ(ld::total_steps(c, 1000), 8 * c.epochs);  // ceil(1000 / 128) batches per epoch
}

TEST(DiffusionChunks, TrainingReducesTheLossOnAFixedWindowSet) {
  // A tiny network memorises a handful of windows: the denoising loss must fall.
  auto recipe = ld::maniskill_recipe();
  recipe.down_dims = {8, 16};
  recipe.embed_dim = 8;
  recipe.batch_size = 16;
  recipe.lr = 3e-3;
  recipe.warmup_steps = 10;
  recipe.total_iters = 300;
  auto spec = ld::spec_for(recipe, 3, 2);
  spec.groups = 4;
  policies::DiffusionPolicy policy(spec);
  core::Rng rng(5);
  policy.init(rng);
  std::vector<ld::Demo> demos;
  for (int e = 0; e < 4; ++e) {
    ld::Demo d;
    d.length = 20;
    for (int t = 0; t <= 20; ++t)
      for (int k = 0; k < 3; ++k) d.obs.push_back(0.1f * t + k + e);
    for (int t = 0; t < 20; ++t)
      for (int k = 0; k < 2; ++k) d.actions.push_back(k == 0 ? 0.5f : -0.5f * (e % 2));
    demos.push_back(d);
  }
  const auto w =
      ld::make_windows(demos, recipe.windowing, 3, 2, spec.obs_horizon, spec.pred_horizon, spec.action_horizon);
  ld::Trainer trainer(policy, recipe, 9);
  double first = 0, last = 0;
  for (int s = 0; s < 300; ++s) {
    const double l = trainer.step(w);
    ASSERT_TRUE(std::isfinite(l));
    if (s < 20) first += l / 20;
    if (s >= 280) last += l / 20;
  }
  EXPECT_LT(last, 0.6 * first);
  ASSERT_NE(trainer.ema(), nullptr);
  EXPECT_EQ(trainer.ema()->num_updates(), 300);
}
