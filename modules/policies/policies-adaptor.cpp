module;
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>
module mimic.policies;
import mimic.core;

namespace mimic::policies {

namespace {

// The deterministic mode's noise stream ("determin"): the same for every row and episode, so an
// episode depends on its observations only.
constexpr std::uint64_t kDeterministicSeed = 0x64657465726d696eull;

PolicySpec actor_spec(const DiffusionSpec& s) {
  PolicySpec p;
  p.kind = PolicyKind::diffusion;
  p.obs_dim = s.obs_dim;
  p.act_dim = s.act_dim;
  return p;
}

}  // namespace

DiffusionActor::DiffusionActor(std::unique_ptr<DiffusionPolicy> policy)
    : Policy(actor_spec(policy->spec())), policy_(std::move(policy)) {}

DiffusionActor::DiffusionActor(const DiffusionSpec& spec) : DiffusionActor(std::make_unique<DiffusionPolicy>(spec)) {}

void DiffusionActor::ensure_rows(int n) {
  if (n == n_) return;
  // A new batch size is a new set of episodes (DiffusionPolicy::act resets on it as well).
  n_ = n;
  policy_->reset(n);
  det_rngs_.assign(static_cast<std::size_t>(n), core::Rng(kDeterministicSeed));
  all_.assign(static_cast<std::size_t>(n), 1);
}

void DiffusionActor::begin_episodes(int n, std::span<const int> rows) {
  core::check(n > 0, "DiffusionActor::begin_episodes: n must be positive");
  if (n != n_) {
    ensure_rows(n);
    return;
  }
  for (int i : rows) {
    core::check(i >= 0 && i < n, "DiffusionActor::begin_episodes: row out of range");
    policy_->reset_env(i);
    det_rngs_[static_cast<std::size_t>(i)] = core::Rng(kDeterministicSeed);
  }
}

void DiffusionActor::act(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
                         std::span<core::Rng> rngs) {
  ensure_rows(n);
  act_active(obs, n, actions, mode, rngs, all_);
}

void DiffusionActor::act_active(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
                                std::span<core::Rng> rngs, std::span<const std::uint8_t> active) {
  ensure_rows(n);
  core::check(mode == ActMode::deterministic || rngs.size() >= static_cast<std::size_t>(n),
              "DiffusionActor::act: sample mode needs one rng per row");
  policy_->act(obs, n, actions, mode == ActMode::deterministic ? std::span<core::Rng>(det_rngs_) : rngs, active);
}

void DiffusionActor::log_prob(std::span<const float>, std::span<const float>, int, std::span<float>) {
  core::check(false, "DiffusionActor::log_prob: a diffusion policy has no tractable log-density");
}

double DiffusionActor::loss_backward(std::span<const float>, std::span<const float>, int, std::span<const float>) {
  core::check(false,
              "DiffusionActor::loss_backward: train a diffusion policy with mimic.learners.diffusion "
              "(mimic train --algo diffusion), on windows of observations and action chunks");
  return 0.0;
}

}  // namespace mimic::policies
