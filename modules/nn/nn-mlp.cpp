module;
#include <algorithm>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.nn;

import mimic.core;

namespace mimic::nn {

LinearLayer add_linear(ParamSet& params, std::string_view prefix, int in, int out) {
  if (!(in > 0 && out > 0)) [[unlikely]]
    core::fail("add_linear: '" + std::string(prefix) + "' needs positive sizes, got in " + std::to_string(in) +
               ", out " + std::to_string(out));
  LinearLayer l;
  l.in = in;
  l.out = out;
  l.weight = params.add(std::string(prefix) + ".weight", {out, in});
  l.bias = params.add(std::string(prefix) + ".bias", {out});
  return l;
}

Mlp add_mlp(ParamSet& params, std::string_view prefix, const MlpSpec& spec) {
  if (!(spec.in > 0 && spec.out > 0 && spec.depth >= 0 && (spec.depth == 0 || spec.hidden > 0))) [[unlikely]]
    core::fail("add_mlp: bad spec for '" + std::string(prefix) + "' (in " + std::to_string(spec.in) + ", hidden " +
               std::to_string(spec.hidden) + ", out " + std::to_string(spec.out) + ", depth " +
               std::to_string(spec.depth) + ")");
  Mlp m;
  m.spec = spec;
  for (int l = 0; l <= spec.depth; ++l) {
    const int in = l == 0 ? spec.in : spec.hidden;
    const int out = l == spec.depth ? spec.out : spec.hidden;
    m.layers.push_back(add_linear(params, std::string(prefix) + "." + std::to_string(2 * l), in, out));
  }
  return m;
}

void init_mlp(ParamSet& params, const Mlp& mlp, core::Rng& rng) {
  for (const LinearLayer& l : mlp.layers) init_linear(params, l.weight, l.bias, rng);
}

MlpWorkspace::MlpWorkspace(const Mlp& mlp, int max_batch_rows) : max_batch(max_batch_rows) {
  core::check(max_batch_rows > 0, "MlpWorkspace: max_batch must be positive");
  core::check(!mlp.layers.empty(), "MlpWorkspace: the MLP has no layers");
  int widest = mlp.spec.in;
  for (const LinearLayer& l : mlp.layers) {
    const std::size_t n = static_cast<std::size_t>(max_batch_rows) * l.out;
    pre.push_back(std::make_unique<float[]>(n));
    post.push_back(std::make_unique<float[]>(n));
    widest = std::max({widest, l.in, l.out});
  }
  for (auto& d : dbuf) d = std::make_unique<float[]>(static_cast<std::size_t>(max_batch_rows) * widest);
  std::size_t largest = 0;
  for (const LinearLayer& l : mlp.layers)
    largest = std::max(largest, static_cast<std::size_t>(l.in) * transpose_ld(l.out));
  weight_t = std::make_unique<float[]>(largest);
}

namespace {

constexpr int kRowsPathMaxBatch = 4;  // up to here mlp_infer streams the weights once per row

Activation layer_activation(const Mlp& mlp, std::size_t l) {
  return l + 1 == mlp.layers.size() ? mlp.spec.output_activation : mlp.spec.activation;
}

void check_batch(const Mlp& mlp, const MlpWorkspace& ws, std::size_t x_size, int batch, const char* op) {
  if (!(batch > 0 && batch <= ws.max_batch)) [[unlikely]]
    core::fail(std::string(op) + ": batch " + std::to_string(batch) + " outside [1, " + std::to_string(ws.max_batch) +
               "] of the workspace");
  if (!(x_size == static_cast<std::size_t>(batch) * mlp.spec.in)) [[unlikely]]
    core::fail(std::string(op) + ": x has " + std::to_string(x_size) + " floats, expected (" + std::to_string(batch) +
               " x " + std::to_string(mlp.spec.in) + ")");
  if (!(ws.pre.size() == mlp.layers.size())) [[unlikely]]
    core::fail(std::string(op) + ": workspace was built for another MLP");
}

// Runs every layer; returns the last layer's post-activation buffer.
const float* run_forward(const Mlp& mlp, const ParamSet& params, const float* x, int batch, MlpWorkspace& ws) {
  const float* h = x;
  for (std::size_t l = 0; l < mlp.layers.size(); ++l) {
    const LinearLayer& L = mlp.layers[l];
    const float* w = params.values(L.weight).data();
    const float* b = params.values(L.bias).data();
    const Activation act = layer_activation(mlp, l);
    if (act == Activation::relu) {
      // ReLU and tanh backward read only the post-activation, so it is computed in place in post.
      linear_relu_forward(ws.post[l].get(), h, w, b, batch, L.in, L.out, ws.weight_t.get());
      h = ws.post[l].get();
      continue;
    }
    float* pre = act == Activation::tanh ? ws.post[l].get() : ws.pre[l].get();
    linear_forward(pre, h, w, b, batch, L.in, L.out, ws.weight_t.get());
    if (act == Activation::none) {
      h = pre;
    } else {
      activation_forward(act, ws.post[l].get(), pre, batch * L.out);
      h = ws.post[l].get();
    }
  }
  return h;
}

}  // namespace

ForwardResult mlp_forward(const Mlp& mlp, const ParamSet& params, std::span<const float> x, int batch,
                          MlpWorkspace& ws) {
  check_batch(mlp, ws, x.size(), batch, "mlp_forward");
  const float* out = run_forward(mlp, params, x.data(), batch, ws);
  ws.batch = batch;
  const int n = batch * mlp.spec.out;
  return ForwardResult{std::span<const float>(out, static_cast<std::size_t>(n)), all_finite(out, n)};
}

void mlp_backward(const Mlp& mlp, ParamSet& params, std::span<const float> x, std::span<const float> d_output,
                  int batch, MlpWorkspace& ws) {
  check_batch(mlp, ws, x.size(), batch, "mlp_backward");
  if (!(ws.batch == batch)) [[unlikely]]
    core::fail("mlp_backward: batch " + std::to_string(batch) + " differs from the last mlp_forward (" +
               std::to_string(ws.batch) + ")");
  if (!(d_output.size() == static_cast<std::size_t>(batch) * mlp.spec.out)) [[unlikely]]
    core::fail("mlp_backward: d_output has " + std::to_string(d_output.size()) + " floats, expected (" +
               std::to_string(batch) + " x " + std::to_string(mlp.spec.out) + ")");
  const float* d = d_output.data();
  int cur = 0;
  for (std::size_t li = mlp.layers.size(); li-- > 0;) {
    const LinearLayer& L = mlp.layers[li];
    const Activation act = layer_activation(mlp, li);
    const float* dpre = d;
    if (act != Activation::none) {
      float* buf = ws.dbuf[cur].get();
      // relu and tanh were computed in place in post (their backward never reads pre).
      const float* pre = act == Activation::mish ? ws.pre[li].get() : ws.post[li].get();
      activation_backward(act, buf, d, pre, ws.post[li].get(), batch * L.out);
      dpre = buf;
    }
    const float* inp =
        li == 0 ? x.data()
                : (layer_activation(mlp, li - 1) == Activation::none ? ws.pre[li - 1].get() : ws.post[li - 1].get());
    float* dinp = li == 0 ? nullptr : ws.dbuf[1 - cur].get();
    linear_backward(dinp, params.grads(L.weight).data(), params.grads(L.bias).data(), dpre, inp,
                    params.values(L.weight).data(), batch, L.in, L.out, /*accumulate_dinp=*/false);
    d = dinp;
    cur = 1 - cur;
  }
}

bool mlp_infer(const Mlp& mlp, const ParamSet& params, std::span<const float> x, std::span<float> y, int batch,
               MlpWorkspace& ws) {
  check_batch(mlp, ws, x.size(), batch, "mlp_infer");
  const int n = batch * mlp.spec.out;
  if (y.size() != static_cast<std::size_t>(n)) [[unlikely]]
    core::fail("mlp_infer: y has " + std::to_string(y.size()) + " floats, expected (" + std::to_string(batch) + " x " +
               std::to_string(mlp.spec.out) + ")");
  ws.batch = 0;  // the activations will no longer match a training forward
  if (batch > kRowsPathMaxBatch) {
    const float* out = run_forward(mlp, params, x.data(), batch, ws);
    std::memcpy(y.data(), out, sizeof(float) * n);
    return all_finite(y.data(), n);
  }
  // Few rows: matrix-vector products straight from the weights, ReLU fused, last layer into y.
  const float* h = x.data();
  for (std::size_t l = 0; l < mlp.layers.size(); ++l) {
    const LinearLayer& L = mlp.layers[l];
    const bool last = l + 1 == mlp.layers.size();
    float* dst = last ? y.data() : ws.pre[l].get();
    const Activation act = layer_activation(mlp, l);
    linear_forward_rows(dst, h, params.values(L.weight).data(), params.values(L.bias).data(), batch, L.in, L.out,
                        act == Activation::relu);
    if (act != Activation::relu && act != Activation::none) activation_forward(act, dst, dst, batch * L.out);
    h = dst;
  }
  return all_finite(y.data(), n);
}

}  // namespace mimic::nn
