module;
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
module mimic.nn;

import mimic.core;
import mimic.tensor;
import mimic.autodiff;

namespace mimic::nn {

namespace {
tensor::Shape shape_of(const ParamInfo& info) {
  tensor::Shape s;
  s.rank = static_cast<int>(info.shape.size());
  for (int i = 0; i < s.rank; ++i) s.dims[i] = info.shape[i];
  return s;
}

struct ConvParams {
  ParamId weight;
  ParamId bias;
};

// Both conv layers take the same sizes and differ only in the weight's layout, (out, in, k) for
// Conv1d and (in, out, k) for ConvTranspose1d (PyTorch's), so they share the check and the
// parameters; weight is added before bias, which fixes the ParamSet (and checkpoint) order.
ConvParams add_conv_params(ParamSet& params, std::string_view fn, std::string_view prefix, int in, int out, int kernel,
                           int stride, int padding, bool transposed) {
  if (!(in > 0 && out > 0 && kernel > 0 && stride > 0 && padding >= 0)) [[unlikely]]
    core::fail(std::string(fn) + ": '" + std::string(prefix) + "' has a bad size (in " + std::to_string(in) + ", out " +
               std::to_string(out) + ", kernel " + std::to_string(kernel) + ")");
  const ParamId weight =
      params.add(std::string(prefix) + ".weight", {transposed ? in : out, transposed ? out : in, kernel});
  return {weight, params.add(std::string(prefix) + ".bias", {out})};
}
}  // namespace

Var param(Tape& tape, ParamSet& params, ParamId id) {
  const tensor::Shape s = shape_of(params.info(id));
  return tape.param(tensor::View<const float>(params.values(id).data(), s),
                    tensor::View<float>(params.grads(id).data(), s));
}

Var frozen(Tape& tape, const ParamSet& params, ParamId id) {
  return tape.input(tensor::View<const float>(params.values(id).data(), shape_of(params.info(id))));
}

Var linear(Tape& tape, ParamSet& params, const LinearLayer& layer, Var x) {
  return tape.linear(x, param(tape, params, layer.weight), param(tape, params, layer.bias));
}

Var activate(Tape& tape, Activation act, Var x) {
  switch (act) {
    case Activation::none:
      return x;
    case Activation::relu:
      return tape.relu(x);
    case Activation::tanh:
      return tape.tanh(x);
    case Activation::mish:
      return tape.mish(x);
  }
  return x;
}

Var mlp(Tape& tape, ParamSet& params, const Mlp& m, Var x) {
  Var h = x;
  for (std::size_t l = 0; l < m.layers.size(); ++l) {
    h = linear(tape, params, m.layers[l], h);
    h = activate(tape, l + 1 == m.layers.size() ? m.spec.output_activation : m.spec.activation, h);
  }
  return h;
}

Conv1dLayer add_conv1d(ParamSet& params, std::string_view prefix, int in, int out, int kernel, int stride,
                       int padding) {
  const ConvParams p = add_conv_params(params, "add_conv1d", prefix, in, out, kernel, stride, padding, false);
  return {p.weight, p.bias, in, out, kernel, stride, padding};
}

Var conv1d(Tape& tape, ParamSet& params, const Conv1dLayer& layer, Var x) {
  return tape.conv1d(x, param(tape, params, layer.weight), param(tape, params, layer.bias), layer.stride,
                     layer.padding);
}

ConvTranspose1dLayer add_conv_transpose1d(ParamSet& params, std::string_view prefix, int in, int out, int kernel,
                                          int stride, int padding) {
  const ConvParams p = add_conv_params(params, "add_conv_transpose1d", prefix, in, out, kernel, stride, padding, true);
  return {p.weight, p.bias, in, out, kernel, stride, padding};
}

Var conv_transpose1d(Tape& tape, ParamSet& params, const ConvTranspose1dLayer& layer, Var x) {
  return tape.conv_transpose1d(x, param(tape, params, layer.weight), param(tape, params, layer.bias), layer.stride,
                               layer.padding);
}

GroupNormLayer add_group_norm(ParamSet& params, std::string_view prefix, int groups, int channels) {
  if (!(groups > 0 && channels > 0 && channels % groups == 0)) [[unlikely]]
    core::fail("add_group_norm: '" + std::string(prefix) + "': " + std::to_string(channels) +
               " channels do not split into " + std::to_string(groups) + " groups");
  GroupNormLayer l{params.add(std::string(prefix) + ".weight", {channels}),
                   params.add(std::string(prefix) + ".bias", {channels}), groups, channels};
  return l;
}

Var group_norm(Tape& tape, ParamSet& params, const GroupNormLayer& layer, Var x) {
  return tape.group_norm(x, layer.groups, param(tape, params, layer.weight), param(tape, params, layer.bias), 1e-5f);
}

void sinusoidal_embedding(std::span<float> out, std::span<const float> t, int dim) {
  if (!(dim >= 4 && dim % 2 == 0)) [[unlikely]]
    core::fail("sinusoidal_embedding: dim " + std::to_string(dim) + " must be even and at least 4");
  if (out.size() != t.size() * static_cast<std::size_t>(dim)) [[unlikely]]
    core::fail("sinusoidal_embedding: out has " + std::to_string(out.size()) + " floats, expected (" +
               std::to_string(t.size()) + " x " + std::to_string(dim) + ")");
  const int half = dim / 2;
  // The reference computes the frequencies in float32: exp(arange(half) · −(ln 10000 / (half − 1))).
  const float scale = -static_cast<float>(std::log(10000.0) / (half - 1));
  for (std::size_t b = 0; b < t.size(); ++b)
    for (int i = 0; i < half; ++i) {
      const float f = std::exp(static_cast<float>(i) * scale);
      const float arg = t[b] * f;
      out[b * dim + i] = std::sin(arg);
      out[b * dim + half + i] = std::cos(arg);
    }
}

Var sinusoidal_embedding(Tape& tape, std::span<float> scratch, std::span<const float> t, int dim) {
  sinusoidal_embedding(scratch, t, dim);
  return tape.input(tensor::View<const float>(
      scratch.data(), tensor::Shape{static_cast<std::int64_t>(t.size()), static_cast<std::int64_t>(dim)}));
}

}  // namespace mimic::nn
