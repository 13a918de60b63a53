module;
#include <memory>
#include <span>
#include <string_view>
#include <vector>
export module mimic.nn:mlp;

import mimic.core;
import :params;
import :kernels;

export namespace mimic::nn {

/// One Linear layer's parameters: weight (out x in), bias (out).
struct LinearLayer {
  ParamId weight;
  ParamId bias;
  int in = 0;
  int out = 0;
};

/// Adds "<prefix>.weight" (out x in) and "<prefix>.bias" (out) to `params`.
LinearLayer add_linear(ParamSet& params, std::string_view prefix, int in, int out);

/// docs/algorithms.md §1.1 mlp(in, hidden, out, depth): depth 0 is Linear(in, out); otherwise
/// Linear(in, hidden), act, (depth − 1) × [Linear(hidden, hidden), act], Linear(hidden, out),
/// then the optional output activation.
struct MlpSpec {
  int in = 0;
  int hidden = 0;
  int out = 0;
  int depth = 2;
  Activation activation = Activation::relu;
  Activation output_activation = Activation::none;
};

/// An MLP's layers as handles into a ParamSet; parameters are named "<prefix>.{0,2,…,2·depth}.{weight,bias}"
/// (the Sequential indices of the PyTorch reference).
struct Mlp {
  MlpSpec spec;
  std::vector<LinearLayer> layers;  // depth + 1 layers, input to output
};

/// Adds an MLP's parameters (zeros) to `params` under `prefix` (e.g. "trunk").
Mlp add_mlp(ParamSet& params, std::string_view prefix, const MlpSpec& spec);
/// PyTorch default initialisation of every layer, in layer order (weight then bias).
void init_mlp(ParamSet& params, const Mlp& mlp, core::Rng& rng);

/// Preallocated activations and gradient buffers for batches up to max_batch; reused each step
/// (llm.c style: plain buffers, sized once, so a step never allocates).
struct MlpWorkspace {
  /// Allocates every buffer for `mlp` and batches of at most `max_batch` rows.
  MlpWorkspace(const Mlp& mlp, int max_batch);

  int max_batch = 0;
  int batch = 0;                               // rows of the last mlp_forward
  std::vector<std::unique_ptr<float[]>> pre;   // per layer (max_batch x width): before the activation
  std::vector<std::unique_ptr<float[]>> post;  // per layer (max_batch x width): after it (aliases pre for none)
  std::unique_ptr<float[]> dbuf[2];            // (max_batch x widest): ping-pong activation gradients
  std::unique_ptr<float[]> weight_t;  // (largest in·transpose_ld(out)): a layer's transposed weight (forward scratch)
};

/// Result of a forward pass.
struct ForwardResult {
  std::span<const float> output;  // (batch x out), inside the workspace
  bool finite = true;             // false when any output is NaN or ±Inf: do not step on it
};

/// Forward pass for training: x (batch x in) → output, keeping the activations mlp_backward needs.
ForwardResult mlp_forward(const Mlp& mlp, const ParamSet& params, std::span<const float> x, int batch,
                          MlpWorkspace& ws);

/// Backward pass of the last mlp_forward (same x and batch): accumulates (+=) parameter gradients
/// into params.grads() from d_output (batch x out), the loss gradient w.r.t. the output.
void mlp_backward(const Mlp& mlp, ParamSet& params, std::span<const float> x, std::span<const float> d_output,
                  int batch, MlpWorkspace& ws);

/// No-grad inference: y (batch x out) = mlp(x). Uses the workspace only as scratch; batch 1 takes
/// a matrix-vector path. Returns false when y contains NaN or ±Inf.
bool mlp_infer(const Mlp& mlp, const ParamSet& params, std::span<const float> x, std::span<float> y, int batch,
               MlpWorkspace& ws);

}  // namespace mimic::nn
