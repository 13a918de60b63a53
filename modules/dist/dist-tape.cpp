module;
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
module mimic.dist;

import mimic.core;
import mimic.autodiff;

namespace mimic::dist {

namespace {
constexpr float kHalfLog2Pi = 0.918938533204672742f;  // ½ ln 2π
}

Var gaussian_std(Tape& tape, Var raw_log_std, const GaussianConfig& config) {
  Var ls = config.clamp_log_std ? tape.clamp(raw_log_std, config.log_std_min, config.log_std_max) : raw_log_std;
  Var sigma = tape.exp(ls);
  return config.std_eps != 0.0f ? tape.add_scalar(sigma, config.std_eps) : sigma;
}

Var gaussian_log_prob(Tape& tape, Var actions, Var mean, Var raw_log_std, const GaussianConfig& config) {
  Var ls = config.clamp_log_std ? tape.clamp(raw_log_std, config.log_std_min, config.log_std_max) : raw_log_std;
  Var sigma = tape.exp(ls);
  Var log_sigma = ls;
  if (config.std_eps != 0.0f) {
    // torch: scale = exp(ls) + ε, log_scale = scale.log().
    sigma = tape.add_scalar(sigma, config.std_eps);
    log_sigma = tape.log(sigma);
  }
  Var z = tape.div(tape.square(tape.sub(actions, mean)), tape.mul_scalar(tape.square(sigma), 2.0f));
  Var per_dim = tape.add_scalar(tape.neg(tape.add(z, log_sigma)), -kHalfLog2Pi);
  return tape.sum(per_dim, -1);
}

Var gaussian_entropy(Tape& tape, Var raw_log_std, const GaussianConfig& config) {
  Var ls = config.clamp_log_std ? tape.clamp(raw_log_std, config.log_std_min, config.log_std_max) : raw_log_std;
  Var log_sigma = config.std_eps != 0.0f ? tape.log(tape.add_scalar(tape.exp(ls), config.std_eps)) : ls;
  return tape.sum(tape.add_scalar(log_sigma, 0.5f + kHalfLog2Pi), -1);
}

Var gaussian_nll(Tape& tape, Var out, Var actions, const GaussianConfig& config) {
  const auto& s = tape.shape(out);
  if (s.rank != 2 || s[1] % 2 != 0) [[unlikely]]
    core::fail("gaussian_nll: out must be (batch, 2·dim)");
  const std::int64_t dim = s[1] / 2;
  Var mean = tape.slice(out, 1, 0, dim);
  Var log_std = tape.slice(out, 1, dim, dim);
  return tape.neg(tape.mean_all(gaussian_log_prob(tape, actions, mean, log_std, config)));
}

Var categorical_log_prob(Tape& tape, Var logits, std::span<const std::int64_t> classes) {
  return tape.categorical_log_prob(logits, classes);
}

Var categorical_entropy(Tape& tape, Var logits) {
  Var lp = tape.log_softmax(logits);
  return tape.neg(tape.sum(tape.mul(tape.exp(lp), lp), -1));
}

}  // namespace mimic::dist
