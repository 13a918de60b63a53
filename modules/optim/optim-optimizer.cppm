module;
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>
export module mimic.optim:optimizer;

import mimic.nn;

export namespace mimic::optim {

/// Which PyTorch optimiser an Optimizer reproduces.
enum class OptimizerKind { sgd, adam, adamw };

/// Hyper-parameters, Python floats as in PyTorch (each is rounded to float32 where PyTorch rounds it,
/// when it is applied to a float32 tensor) (PyTorch's names and defaults; AdamW's weight decay default is 0.01, see
/// adamw()).
struct OptimizerConfig {
  OptimizerKind kind = OptimizerKind::adam;
  double lr = 1e-3;           // base learning rate (a schedule scales it per step)
  double beta1 = 0.9;         // Adam/AdamW
  double beta2 = 0.999;       // Adam/AdamW
  double eps = 1e-8;          // Adam/AdamW
  double weight_decay = 0.0;  // L2 (SGD, Adam: g += wd·p) or decoupled (AdamW: p *= 1 − lr·wd)
  double momentum = 0.0;      // SGD
  double dampening = 0.0;     // SGD
  bool nesterov = false;      // SGD
};

/// torch.optim.Adam defaults with the given lr.
OptimizerConfig adam(double lr = 1e-3, double weight_decay = 0.0);
/// torch.optim.AdamW defaults (weight decay 0.01) with the given lr.
OptimizerConfig adamw(double lr = 1e-3, double weight_decay = 0.01);
/// torch.optim.SGD with the given lr and momentum.
OptimizerConfig sgd(double lr, double momentum = 0.0, double weight_decay = 0.0);

/// One named piece of optimiser state for checkpoints ("exp_avg", "exp_avg_sq", "momentum_buffer").
struct StateView {
  std::string_view name;
  std::span<float> values;  // (n), the same layout as the parameter slab
};

/// SGD / Adam / AdamW over one flat parameter slab, with PyTorch's exact float32 update formulas
/// (docs/algorithms.md §1.3). State is one buffer per moment, laid out like the slab. step() never allocates.
class Optimizer {
 public:
  /// An optimiser for a slab of `n` floats.
  Optimizer(std::size_t n, const OptimizerConfig& config);
  /// An optimiser for every parameter of `params` (its whole slab).
  Optimizer(const nn::ParamSet& params, const OptimizerConfig& config);

  /// One update with learning rate `lr` (the scheduled value; 0 still advances t and the moments).
  void step(std::span<float> params, std::span<const float> grads, double lr);
  /// One update of a ParamSet with its own gradients and learning rate `lr`.
  void step(nn::ParamSet& params, double lr);
  /// One update at the configured base lr.
  void step(nn::ParamSet& params) { step(params, config_.lr); }

  /// The configuration.
  [[nodiscard]] const OptimizerConfig& config() const { return config_; }
  /// Completed steps t (PyTorch's state["step"]).
  [[nodiscard]] std::int64_t step_count() const { return step_; }
  /// Restores t (from a checkpoint).
  void set_step_count(std::int64_t t);
  /// Slab length this optimiser updates.
  [[nodiscard]] std::size_t size() const { return n_; }
  /// The state buffers by name, writable so a checkpoint can restore them (Adam: exp_avg,
  /// exp_avg_sq; SGD with momentum: momentum_buffer; plain SGD: none).
  [[nodiscard]] std::vector<StateView> state();
  /// Zeroes the moments and t.
  void reset();

 private:
  OptimizerConfig config_;
  std::size_t n_ = 0;
  std::int64_t step_ = 0;
  std::vector<float> m_;  // (n) exp_avg, or the SGD momentum buffer
  std::vector<float> v_;  // (n) exp_avg_sq
};

/// clip_grad_norm_(max_norm, norm 2): returns the total norm before clipping and scales the
/// gradients by max_norm / (norm + 1e-6) when that is below 1 (PyTorch's rule).
float clip_grad_norm(std::span<float> grads, float max_norm);
/// clip_grad_norm on a ParamSet's gradient slab.
float clip_grad_norm(nn::ParamSet& params, float max_norm);

}  // namespace mimic::optim
