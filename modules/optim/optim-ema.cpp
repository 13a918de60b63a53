module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>
module mimic.optim;

import mimic.core;
import mimic.nn;

namespace mimic::optim {

Ema::Ema(std::span<const float> params, const EmaConfig& config)
    : config_(config), shadow_(params.begin(), params.end()) {
  core::check(config.max_decay >= 0 && config.max_decay <= 1, "Ema: max_decay must lie in [0, 1]");
  core::check(config.fixed_decay >= 0 && config.fixed_decay <= 1, "Ema: fixed_decay must lie in [0, 1]");
}

Ema::Ema(const nn::ParamSet& params, const EmaConfig& config) : Ema(params.values(), config) {}

void Ema::set_num_updates(std::int64_t n) {
  core::check(n >= 0, "Ema::set_num_updates: negative count");
  n_ = n;
}

double Ema::next_decay() const {
  switch (config_.rule) {
    case EmaRule::diffusers: {
      // diffusers EMAModel.get_decay(optimization_step) after the increment, update_after_step 0.
      const std::int64_t s = std::max<std::int64_t>(0, n_ + 1 - 1);
      if (s <= 0) return 0.0;
      return std::min((1.0 + static_cast<double>(s)) / (10.0 + static_cast<double>(s)), config_.max_decay);
    }
    case EmaRule::dp_reference: {
      // real-stanford EMAModel: get_decay(optimization_step) *before* the increment, inv_gamma 1, min 0.
      const std::int64_t s = std::max<std::int64_t>(0, n_ - 1);
      if (s <= 0) return 0.0;
      const double d = 1.0 - std::pow(1.0 + static_cast<double>(s), -config_.power);
      return std::clamp(d, 0.0, config_.max_decay);
    }
    case EmaRule::fixed:
      return config_.fixed_decay;
  }
  return 0.0;
}

double Ema::step(std::span<const float> params) {
  if (!(params.size() == shadow_.size())) [[unlikely]]
    core::fail("Ema::step: params have " + std::to_string(params.size()) + " floats, the shadow " +
               std::to_string(shadow_.size()));
  const double d = next_decay();
  ++n_;
  float* __restrict s = shadow_.data();
  const float* __restrict p = params.data();
  const std::size_t n = shadow_.size();
  if (config_.rule == EmaRule::diffusers) {
    // s_param.sub_(one_minus_decay * (s_param - param)): the factor is a Python float.
    const float omd = static_cast<float>(1.0 - d);
    for (std::size_t i = 0; i < n; ++i) s[i] -= omd * (s[i] - p[i]);
  } else {
    // ema.mul_(decay); ema.add_(param, alpha=1 - decay)
    const float fd = static_cast<float>(d), omd = static_cast<float>(1.0 - d);
    for (std::size_t i = 0; i < n; ++i) s[i] = s[i] * fd + omd * p[i];
  }
  return d;
}

void Ema::copy_to(std::span<float> params) const {
  if (!(params.size() == shadow_.size())) [[unlikely]]
    core::fail("Ema::copy_to: params have " + std::to_string(params.size()) + " floats, the shadow " +
               std::to_string(shadow_.size()));
  std::copy(shadow_.begin(), shadow_.end(), params.begin());
}

}  // namespace mimic::optim
