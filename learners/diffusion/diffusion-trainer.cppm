module;
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>
export module mimic.learners.diffusion:trainer;
import mimic.core;
import mimic.optim;
import mimic.policies;
import :chunks;

export namespace mimic::learners::diffusion {

/// A named training recipe (issue 5 §3, docs/algorithms.md §6.1): horizons, schedule, windowing,
/// optimiser, LR schedule, EMA and the training length.
struct Recipe {
  std::string name;  // "course" or "maniskill"
  int obs_horizon = 2, pred_horizon = 16, action_horizon = 8;
  policies::BetaSchedule schedule = policies::BetaSchedule::squaredcos_cap_v2;
  bool clip_sample = true;
  policies::DdpmVariant variant = policies::DdpmVariant::diffusers;
  Windowing windowing = Windowing::maniskill;
  bool minmax_normalize = false;  // per-dimension min–max to [−1, 1] (course)
  int embed_dim = 64;
  std::vector<int> down_dims = {64, 128, 256};
  double lr = 1e-4, beta1 = 0.95, beta2 = 0.999, weight_decay = 1e-6;
  std::int64_t warmup_steps = 500;  // absolute warmup (maniskill); ignored when warmup_fraction > 0
  double warmup_fraction = 0.0;     // course: W = T // 10
  int batch_size = 256;
  bool drop_last = true;         // maniskill drops the partial batch; the course keeps it
  std::int64_t total_iters = 0;  // iteration-based length (maniskill); 0 = epochs
  int epochs = 0;                // epoch-based length (course)
  bool ema = true;               // diffusers EMA, evaluated and saved beside the raw weights
  std::int64_t eval_every = 0;   // periodic evaluation (iterations; 0 = only at the end)
};

/// The 579 handout recipe with mimic's documented deviations ([64, 128, 256] network, more epochs).
Recipe course_recipe();
/// The MS-DP recipe.
Recipe maniskill_recipe();
/// The recipe called `name`; the error lists the valid ones.
core::Expected<Recipe> recipe_by_name(std::string_view name);

/// A diffusion policy spec for an env's sizes under a recipe (statistics left empty).
policies::DiffusionSpec spec_for(const Recipe& recipe, int obs_dim, int act_dim);

/// Total optimiser steps of a recipe over `n_windows` windows.
std::int64_t total_steps(const Recipe& recipe, std::int64_t n_windows);

/// One training step after another on a ChunkData (docs/algorithms.md §6.4): minibatch from a seeded
/// epoch permutation, ε ~ N(0, I), t ~ U{0..T−1}, MSE on the predicted noise, backward, AdamW at
/// the scheduled lr, then the EMA update. Nothing allocates after the first step.
class Trainer {
 public:
  /// Trains `policy` (kept by reference) with `recipe`; `seed` drives batches, noise and timesteps.
  Trainer(policies::DiffusionPolicy& policy, const Recipe& recipe, std::uint64_t seed, std::int64_t total_steps = 0);
  /// One step; returns the loss (NaN when the forward pass was not finite; the weights are then
  /// left unchanged).
  double step(const ChunkData& data);
  /// Steps taken.
  [[nodiscard]] std::int64_t steps() const { return step_; }
  /// The learning rate of the next step.
  [[nodiscard]] double next_lr() const { return schedule_.lr(step_); }
  /// The EMA of the weights (null without EMA).
  [[nodiscard]] const optim::Ema* ema() const { return ema_ ? &*ema_ : nullptr; }
  /// Steps per epoch of `data` under this recipe's batching.
  [[nodiscard]] std::int64_t steps_per_epoch(const ChunkData& data) const;

  /// --resume hook (diffusion-resume.cpp): every piece of mutable training state, by reference,
  /// so a snapshot can save and restore it bitwise.
  struct State {
    core::Rng& rng;               // batches, noise and timesteps
    optim::Optimizer& optimizer;  // AdamW moments and t
    optim::Ema* ema;              // null without EMA
    std::int64_t& steps;
    std::vector<std::int64_t>& permutation;  // the current epoch's order
    std::int64_t& cursor;                    // next position in it
  };
  /// The mutable state (see State).
  State state() { return {rng_, opt_, ema_ ? &*ema_ : nullptr, step_, perm_, cursor_}; }

 private:
  void next_batch(const ChunkData& data, int& batch);
  policies::DiffusionPolicy& policy_;
  Recipe recipe_;
  core::Rng rng_;
  optim::Optimizer opt_;
  optim::LrSchedule schedule_;
  std::optional<optim::Ema> ema_;
  policies::UnetGraph graph_;
  std::int64_t step_ = 0;
  std::vector<std::int64_t> perm_;  // (n) the current epoch's order
  std::int64_t cursor_ = 0;
  std::vector<float> cond_, x0_, eps_, xt_, pred_, dpred_;
  std::vector<std::int32_t> t_;
};

}  // namespace mimic::learners::diffusion
