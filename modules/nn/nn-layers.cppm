module;
#include <span>
#include <string_view>
export module mimic.nn:layers;

import mimic.autodiff;
import :params;
import :kernels;
import :mlp;

export namespace mimic::nn {

/// The float32 training tape.
using autodiff::Tape;
/// A value on the tape.
using autodiff::Var;

// Tape-building layers: parameters enter the tape as leaves that reference the ParamSet slabs, so
// Tape::backward() adds into params.grads() exactly like the fused kernels do.

/// A ParamSet entry as a tape parameter (value and gradient referenced, not copied).
Var param(Tape& tape, ParamSet& params, ParamId id);
/// A ParamSet entry as a frozen tape input (no gradient).
Var frozen(Tape& tape, const ParamSet& params, ParamId id);

/// x (…, in) → x·Wᵀ + b (…, out).
Var linear(Tape& tape, ParamSet& params, const LinearLayer& layer, Var x);
/// The activation on the tape (none returns x).
Var activate(Tape& tape, Activation act, Var x);
/// The MLP of `mlp` on the tape: x (batch, in) → (batch, out). The same function as mlp_forward.
Var mlp(Tape& tape, ParamSet& params, const Mlp& mlp, Var x);

/// Conv1d(in, out, k, stride, padding): weight (out x in x k), bias (out).
struct Conv1dLayer {
  ParamId weight;
  ParamId bias;
  int in = 0, out = 0, kernel = 0, stride = 1, padding = 0;
};
/// Adds "<prefix>.weight" (out x in x k) and "<prefix>.bias" (out).
Conv1dLayer add_conv1d(ParamSet& params, std::string_view prefix, int in, int out, int kernel, int stride = 1,
                       int padding = 0);
/// x (B, in, L) → (B, out, L').
Var conv1d(Tape& tape, ParamSet& params, const Conv1dLayer& layer, Var x);

/// ConvTranspose1d(in, out, k, stride, padding): weight (in x out x k), bias (out).
struct ConvTranspose1dLayer {
  ParamId weight;
  ParamId bias;
  int in = 0, out = 0, kernel = 0, stride = 1, padding = 0;
};
/// Adds "<prefix>.weight" (in x out x k) and "<prefix>.bias" (out).
ConvTranspose1dLayer add_conv_transpose1d(ParamSet& params, std::string_view prefix, int in, int out, int kernel,
                                          int stride = 1, int padding = 0);
/// x (B, in, L) → (B, out, L').
Var conv_transpose1d(Tape& tape, ParamSet& params, const ConvTranspose1dLayer& layer, Var x);

/// GroupNorm(groups, channels) with affine weight and bias (channels), eps 1e-5.
struct GroupNormLayer {
  ParamId weight;
  ParamId bias;
  int groups = 0, channels = 0;
};
/// Adds "<prefix>.weight" and "<prefix>.bias" (channels); channels must divide into groups.
GroupNormLayer add_group_norm(ParamSet& params, std::string_view prefix, int groups, int channels);
/// x (B, C) or (B, C, L) → normalised per group, then per-channel affine.
Var group_norm(Tape& tape, ParamSet& params, const GroupNormLayer& layer, Var x);

/// Sinusoidal step embedding (docs/algorithms.md §6.3): out (batch x dim) = [sin(t·f) | cos(t·f)] with
/// f_i = exp(−i·ln(10000)/(dim/2 − 1)), i < dim/2; dim even and ≥ 4.
void sinusoidal_embedding(std::span<float> out, std::span<const float> t, int dim);
/// The embedding as a tape input; `scratch` (batch x dim) holds it and must outlive backward().
Var sinusoidal_embedding(Tape& tape, std::span<float> scratch, std::span<const float> t, int dim);

}  // namespace mimic::nn
