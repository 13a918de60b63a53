module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.learners.diffusion;
import mimic.core;
import mimic.nn;
import mimic.optim;
import mimic.policies;

namespace mimic::learners::diffusion {

Recipe course_recipe() {
  Recipe r;
  r.name = "course";
  r.obs_horizon = 4;
  r.pred_horizon = 12;
  r.action_horizon = 8;
  r.schedule = policies::BetaSchedule::linear;
  r.clip_sample = false;
  r.variant = policies::DdpmVariant::course;
  r.windowing = Windowing::course;
  r.minmax_normalize = true;
  // Documented deviation: the handout's network is [256, 512, 1024] / E 256 (65M parameters, one
  // epoch on a GPU); mimic trains the [64, 128, 256] / E 64 one for more epochs on a CPU.
  r.embed_dim = 64;
  r.down_dims = {64, 128, 256};
  r.lr = 1e-4;
  r.beta1 = 0.9;
  r.beta2 = 0.999;
  r.weight_decay = 1e-6;
  r.warmup_fraction = 0.1;
  r.batch_size = 128;
  r.drop_last = false;
  r.epochs = 6;  // ≈ 1,900 steps on 200 course demonstrations: within 15 minutes on one core
  r.ema = false;
  return r;
}

Recipe maniskill_recipe() {
  Recipe r;
  r.name = "maniskill";
  r.obs_horizon = 2;
  r.pred_horizon = 16;
  r.action_horizon = 8;
  r.schedule = policies::BetaSchedule::squaredcos_cap_v2;
  r.clip_sample = true;
  r.variant = policies::DdpmVariant::diffusers;
  r.windowing = Windowing::maniskill;
  // Deviation: MS-DP feeds ManiSkill's states raw; mimic's observations (Reacher's joint
  // velocities, maze positions) are not in [−1, 1], so the recipe min–max normalises observations
  // and actions (statistics stored in the checkpoint). Reacher-v4 seed 1, 1,000 demonstrations:
  // denoising loss 0.031 and 0.70 success (20 DDIM-10 episodes) after 1,000 steps.
  r.minmax_normalize = true;
  // Deviation: MS-DP's lr 1e-4 is for 30,000 steps of 1,024; mimic's CPU default trains 3,000
  // steps of 128, so the peak is 5e-4. Reacher-v4 seed 1, 1,000 demonstrations, 20 DDIM-10
  // episodes: 0.40 / 0.90 success after 500 / 1,000 steps at 5e-4 against 0.15 / 0.70 at 1e-4;
  // all 3,000 steps at 5e-4: 0.97 over 100 DDIM-10 episodes, 562 s of CPU in all.
  r.lr = 5e-4;
  r.beta1 = 0.95;
  r.beta2 = 0.999;
  r.weight_decay = 1e-6;
  r.warmup_steps = 500;
  // MS-DP's batch is 1024 for 30,000+ iterations on a GPU; mimic's CPU default is smaller/shorter.
  r.batch_size = 128;
  r.drop_last = true;
  r.total_iters = 3000;
  r.ema = true;
  r.eval_every = 2000;
  return r;
}

core::Expected<Recipe> recipe_by_name(std::string_view name) {
  if (name == "course") return course_recipe();
  if (name == "maniskill") return maniskill_recipe();
  return core::make_error(core::ErrorCode::invalid_argument,
                          "unknown recipe '" + std::string(name) + "'; valid: course, maniskill");
}

policies::DiffusionSpec spec_for(const Recipe& r, int obs_dim, int act_dim) {
  policies::DiffusionSpec s;
  s.obs_dim = obs_dim;
  s.act_dim = act_dim;
  s.obs_horizon = r.obs_horizon;
  s.pred_horizon = r.pred_horizon;
  s.action_horizon = r.action_horizon;
  s.embed_dim = r.embed_dim;
  s.down_dims = r.down_dims;
  s.schedule = r.schedule;
  s.clip_sample = r.clip_sample;
  s.variant = r.variant;
  return s;
}

std::int64_t total_steps(const Recipe& r, std::int64_t n_windows) {
  if (r.total_iters > 0) return r.total_iters;
  const std::int64_t per_epoch = r.drop_last ? n_windows / r.batch_size : (n_windows + r.batch_size - 1) / r.batch_size;
  return per_epoch * r.epochs;
}

Trainer::Trainer(policies::DiffusionPolicy& policy, const Recipe& recipe, std::uint64_t seed, std::int64_t total)
    : policy_(policy),
      recipe_(recipe),
      rng_(seed),
      opt_(policy.params(),
           [&] {
             auto c = optim::adamw(recipe.lr, recipe.weight_decay);
             c.beta1 = recipe.beta1;
             c.beta2 = recipe.beta2;
             return c;
           }()),
      graph_(policy.net().layout()) {
  const std::int64_t t = total > 0 ? total : std::max<std::int64_t>(recipe.total_iters, 1);
  schedule_ = recipe.warmup_fraction > 0 ? optim::warmup_cosine_579(recipe.lr, t)
                                         : optim::warmup_cosine_schedule(recipe.lr, recipe.warmup_steps, t);
  if (recipe.ema) ema_.emplace(policy.params(), optim::EmaConfig{});
}

std::int64_t Trainer::steps_per_epoch(const ChunkData& data) const {
  return recipe_.drop_last ? data.n / recipe_.batch_size : (data.n + recipe_.batch_size - 1) / recipe_.batch_size;
}

void Trainer::next_batch(const ChunkData& data, int& batch) {
  const std::int64_t bs = recipe_.batch_size;
  if (static_cast<std::int64_t>(perm_.size()) != data.n) {
    perm_.resize(static_cast<std::size_t>(data.n));
    cursor_ = data.n;  // force a new permutation
  }
  const std::int64_t left = data.n - cursor_;
  if (left <= 0 || (recipe_.drop_last && left < bs)) {
    rng_.permutation(perm_);
    cursor_ = 0;
  }
  batch = static_cast<int>(std::min(bs, data.n - cursor_));
}

double Trainer::step(const ChunkData& data) {
  core::check(data.n >= (recipe_.drop_last ? recipe_.batch_size : 1), "Trainer::step: fewer windows than one batch");
  const auto& spec = policy_.spec();
  core::check(data.obs_dim == spec.obs_dim && data.act_dim == spec.act_dim && data.obs_horizon == spec.obs_horizon &&
                  data.pred_horizon == spec.pred_horizon,
              "Trainer::step: chunk data does not match the policy's sizes");
  int b = 0;
  next_batch(data, b);
  const std::size_t oc = static_cast<std::size_t>(spec.obs_horizon) * spec.obs_dim;
  const std::size_t ac = static_cast<std::size_t>(spec.pred_horizon) * spec.act_dim;
  const std::size_t cap = static_cast<std::size_t>(recipe_.batch_size);
  if (cond_.size() < cap * oc) {
    cond_.resize(cap * oc);
    x0_.resize(cap * ac);
    eps_.resize(cap * ac);
    xt_.resize(cap * ac);
    pred_.resize(cap * ac);
    dpred_.resize(cap * ac);
    t_.resize(cap);
    graph_.reserve(recipe_.batch_size, spec.pred_horizon);
  }
  for (int i = 0; i < b; ++i) {
    const auto w = static_cast<std::size_t>(perm_[static_cast<std::size_t>(cursor_ + i)]);
    std::memcpy(cond_.data() + i * oc, data.obs.data() + w * oc, oc * sizeof(float));
    std::memcpy(x0_.data() + i * ac, data.actions.data() + w * ac, ac * sizeof(float));
  }
  cursor_ += b;
  const std::size_t n = static_cast<std::size_t>(b) * ac;
  rng_.fill_normal(std::span(eps_.data(), n));
  const auto& sched = policy_.schedule();
  for (int i = 0; i < b; ++i) t_[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(rng_.below(sched.num_steps));
  const std::span<const std::int32_t> tb(t_.data(), static_cast<std::size_t>(b));
  policies::add_noise(sched, std::span(xt_.data(), n), std::span<const float>(x0_.data(), n),
                      std::span<const float>(eps_.data(), n), tb, static_cast<int>(ac));
  auto& ps = policy_.params();
  graph_.forward(ps.values().data(), xt_.data(), tb, cond_.data(), b, pred_.data());
  const double loss = nn::mse_forward_backward(dpred_.data(), pred_.data(), eps_.data(), static_cast<int>(n));
  if (!std::isfinite(loss)) return loss;
  ps.zero_grad();
  graph_.backward(ps.values().data(), ps.grads().data(), dpred_.data());
  opt_.step(ps, schedule_.lr(step_));
  ++step_;
  if (ema_) ema_->step(ps);
  return loss;
}

}  // namespace mimic::learners::diffusion
