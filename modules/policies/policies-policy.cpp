module;
#include <memory>
#include <span>
#include <vector>
module mimic.policies;
import mimic.core;

namespace mimic::policies {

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
      obs_scratch_[static_cast<std::size_t>(i) * d + k] = (obs[static_cast<std::size_t>(i) * d + k] - norm.mean[k]) / norm.std[k];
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
      act_scratch_[static_cast<std::size_t>(i) * a + k] = (actions[static_cast<std::size_t>(i) * a + k] - norm.mean[k]) / norm.std[k];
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
    case PolicyKind::mlp: return std::unique_ptr<Policy>(std::make_unique<MlpPolicy>(spec));
    case PolicyKind::gaussian: return std::unique_ptr<Policy>(std::make_unique<GaussianPolicy>(spec));
    case PolicyKind::autoregressive: return std::unique_ptr<Policy>(std::make_unique<AutoregressivePolicy>(spec));
  }
  return core::make_error(core::ErrorCode::invalid_argument, "make_policy: unknown kind");
}

}  // namespace mimic::policies
