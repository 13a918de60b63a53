module;
#include <span>
export module mimic.nn:init;

import mimic.core;
import :params;

export namespace mimic::nn {

/// Fills `values` with U(-bound, bound) draws from `rng` (in order; double draws rounded to float).
void init_uniform(std::span<float> values, float bound, core::Rng& rng);
/// Fills `values` with `value`.
void init_constant(std::span<float> values, float value);

/// PyTorch's Linear.reset_parameters: weight (out x in) then bias (out), both U(±1/√in)
/// (kaiming_uniform with a = √5 gives the same bound). Statistical parity only.
void init_linear(ParamSet& params, ParamId weight, ParamId bias, core::Rng& rng);
/// PyTorch's Conv1d default: weight (out x in x k) then bias (out), both U(±1/√(in·k)).
void init_conv1d(ParamSet& params, ParamId weight, ParamId bias, core::Rng& rng);
/// PyTorch's ConvTranspose1d default: weight (in x out x k), fan_in = out·k, so U(±1/√(out·k)); bias the same.
void init_conv_transpose1d(ParamSet& params, ParamId weight, ParamId bias, core::Rng& rng);
/// PyTorch's GroupNorm default: weight 1, bias 0.
void init_group_norm(ParamSet& params, ParamId weight, ParamId bias);

}  // namespace mimic::nn
