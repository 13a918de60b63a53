module;
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>
module mimic.policies;
import mimic.core;

namespace mimic::policies {

void Policy::act_active(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
                        std::span<core::Rng> rngs, std::span<const std::uint8_t> active) {
  const int d = spec_.obs_dim, a = spec_.act_dim;
  core::check(active.size() >= static_cast<std::size_t>(n) && obs.size() >= static_cast<std::size_t>(n) * d &&
                  actions.size() >= static_cast<std::size_t>(n) * a,
              "Policy::act_active: obs (n x obs_dim), actions (n x act_dim) and n active flags expected");
  // Stateless policies: gather the active rows into one dense batch (outside any hot loop of
  // theirs; rollout() calls act() directly for them).
  std::vector<double> o, out;
  std::vector<core::Rng> r;
  std::vector<int> rows;
  for (int i = 0; i < n; ++i) {
    if (!active[static_cast<std::size_t>(i)]) continue;
    rows.push_back(i);
    o.insert(o.end(), obs.begin() + static_cast<std::ptrdiff_t>(i) * d,
             obs.begin() + static_cast<std::ptrdiff_t>(i + 1) * d);
    if (mode == ActMode::sample) r.push_back(rngs[static_cast<std::size_t>(i)]);
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(n) * a; ++k) actions[k] = 0.0;
  if (rows.empty()) return;
  const int m = static_cast<int>(rows.size());
  out.assign(static_cast<std::size_t>(m) * a, 0.0);
  act(o, m, out, mode, r);
  for (int k = 0; k < m; ++k) {
    const auto i = static_cast<std::size_t>(rows[static_cast<std::size_t>(k)]);
    if (mode == ActMode::sample) rngs[i] = r[static_cast<std::size_t>(k)];
    for (int j = 0; j < a; ++j) actions[i * a + j] = out[static_cast<std::size_t>(k) * a + j];
  }
}

std::span<const float> Policy::prepare_obs(std::span<const double> obs, int n) {
  const int d = spec_.obs_dim;
  core::check(n >= 0 && obs.size() >= static_cast<std::size_t>(n) * d, "Policy: obs must be (n x obs_dim)");
  obs_scratch_.resize(static_cast<std::size_t>(n) * d);
  const auto& norm = spec_.obs_norm;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k) {
      // PyTorch casts the float64 observation to float32 before the network (torch.from_numpy(...).float()).
      float v = static_cast<float>(obs[static_cast<std::size_t>(i) * d + k]);
      if (norm.active()) v = (v - norm.mean[k]) / norm.std[k];
      obs_scratch_[static_cast<std::size_t>(i) * d + k] = v;
    }
  }
  return obs_scratch_;
}

std::span<const float> Policy::prepare_obs(std::span<const float> obs, int n) {
  const int d = spec_.obs_dim;
  core::check(n >= 0 && obs.size() >= static_cast<std::size_t>(n) * d, "Policy: obs must be (n x obs_dim)");
  if (!spec_.obs_norm.active()) return obs.first(static_cast<std::size_t>(n) * d);
  obs_scratch_.resize(static_cast<std::size_t>(n) * d);
  const auto& norm = spec_.obs_norm;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k) {
      obs_scratch_[static_cast<std::size_t>(i) * d + k] =
          (obs[static_cast<std::size_t>(i) * d + k] - norm.mean[k]) / norm.std[k];
    }
  }
  return obs_scratch_;
}

std::span<const float> Policy::prepare_actions(std::span<const float> actions, int n) {
  const int a = spec_.act_dim;
  core::check(actions.size() >= static_cast<std::size_t>(n) * a, "Policy: actions must be (n x act_dim)");
  if (!spec_.act_norm.active()) return actions.first(static_cast<std::size_t>(n) * a);
  act_scratch_.resize(static_cast<std::size_t>(n) * a);
  const auto& norm = spec_.act_norm;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < a; ++k) {
      act_scratch_[static_cast<std::size_t>(i) * a + k] =
          (actions[static_cast<std::size_t>(i) * a + k] - norm.mean[k]) / norm.std[k];
    }
  }
  return act_scratch_;
}

void Policy::emit_actions(std::span<const float> net, int n, std::span<double> actions) const {
  const int a = spec_.act_dim;
  core::check(actions.size() >= static_cast<std::size_t>(n) * a, "Policy::act: actions must be (n x act_dim)");
  const auto& norm = spec_.act_norm;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < a; ++k) {
      float v = net[static_cast<std::size_t>(i) * a + k];
      if (norm.active()) v = v * norm.std[k] + norm.mean[k];
      actions[static_cast<std::size_t>(i) * a + k] = v;
    }
  }
}

}  // namespace mimic::policies

namespace mimic::policies {

core::Expected<std::unique_ptr<Policy>> make_policy(const PolicySpec& spec) {
  if (auto ok = validate(spec); !ok) return ok.error();
  switch (spec.kind) {
    case PolicyKind::mlp:
      return std::unique_ptr<Policy>(std::make_unique<MlpPolicy>(spec));
    case PolicyKind::gaussian:
      return std::unique_ptr<Policy>(std::make_unique<GaussianPolicy>(spec));
    case PolicyKind::autoregressive:
      return std::unique_ptr<Policy>(std::make_unique<AutoregressivePolicy>(spec));
    case PolicyKind::diffusion:
      return core::make_error(core::ErrorCode::invalid_argument,
                              "make_policy: a diffusion policy is built from a DiffusionSpec (make_diffusion_actor) "
                              "or loaded from its checkpoint; train it with --algo diffusion");
  }
  return core::make_error(core::ErrorCode::invalid_argument, "make_policy: unknown kind");
}

}  // namespace mimic::policies
