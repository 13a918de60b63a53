module;
#include <cstdint>
#include <span>
export module mimic.dist:tape;

import mimic.autodiff;
import :gaussian;

export namespace mimic::dist {

/// The float32 training tape.
using autodiff::Tape;
/// A value on the tape.
using autodiff::Var;

// The same distributions on the tape (for training: log_prob is differentiable), built from tape
// primitives so they need no derivative of their own.

/// σ on the tape: exp(clamp(raw_log_std)) + std_eps per `config`.
Var gaussian_std(Tape& tape, Var raw_log_std, const GaussianConfig& config);
/// log π(a) (batch) = Σ_last [−(a−μ)²/(2σ²) − ln σ − ½ ln 2π] with σ = gaussian_std(raw_log_std).
Var gaussian_log_prob(Tape& tape, Var actions, Var mean, Var raw_log_std, const GaussianConfig& config);
/// Entropy (batch) = Σ_last [½ + ½ ln 2π + ln σ].
Var gaussian_entropy(Tape& tape, Var raw_log_std, const GaussianConfig& config);
/// −mean_b log π(a_b) for a trunk output `out` (batch, 2·dim) = [μ | logσ] (579 PolicyGaussian loss).
Var gaussian_nll(Tape& tape, Var out, Var actions, const GaussianConfig& config);

/// log p(c_b) (batch) under logits (batch, k).
Var categorical_log_prob(Tape& tape, Var logits, std::span<const std::int64_t> classes);
/// Entropy (batch) = −Σ_c p_c log p_c under logits (batch, k).
Var categorical_entropy(Tape& tape, Var logits);

}  // namespace mimic::dist
