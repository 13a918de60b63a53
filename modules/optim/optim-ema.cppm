module;
#include <cstdint>
#include <span>
#include <vector>
export module mimic.optim:ema;

import mimic.nn;

export namespace mimic::optim {

/// How the EMA decay d evolves with the update count n (docs/algorithms.md §6.6).
enum class EmaRule {
  diffusers,  ///< n ← n+1, s = max(0, n−1), d = 0 if s = 0 else min((1+s)/(10+s), max_decay); shadow −= (1−d)(shadow −
              ///< p)
  dp_reference,  ///< s = max(0, n−1) before n ← n+1, d = clamp(1 − (1+s)^−power, 0, max_decay); shadow = d·shadow +
                 ///< (1−d)·p
  fixed,         ///< d = fixed_decay every step; shadow = d·shadow + (1−d)·p
};

/// EMA configuration; the defaults are MS-DP's (diffusers, max 0.9999).
struct EmaConfig {
  EmaRule rule = EmaRule::diffusers;
  double max_decay = 0.9999;
  double power = 0.75;         // dp_reference only (diffusers ignores it without ema warmup)
  double fixed_decay = 0.999;  // fixed only
};

/// Exponential moving average of a parameter slab: the shadow starts as a copy of the parameters.
/// step() never allocates.
class Ema {
 public:
  /// Starts the shadow as a copy of `params`.
  Ema(std::span<const float> params, const EmaConfig& config);
  /// Starts the shadow as a copy of a ParamSet's values.
  Ema(const nn::ParamSet& params, const EmaConfig& config);

  /// One update towards `params`; returns the decay used.
  double step(std::span<const float> params);
  /// One update towards a ParamSet's values.
  double step(const nn::ParamSet& params) { return step(params.values()); }
  /// The decay the next step() will use.
  [[nodiscard]] double next_decay() const;

  /// The averaged weights (same layout as the slab).
  [[nodiscard]] std::span<const float> shadow() const { return shadow_; }
  /// Writable shadow, for restoring from a checkpoint.
  [[nodiscard]] std::span<float> shadow_mut() { return shadow_; }
  /// Copies the shadow into `params` (diffusers copy_to, before evaluation and saving).
  void copy_to(std::span<float> params) const;
  /// Copies the shadow into a ParamSet's values.
  void copy_to(nn::ParamSet& params) const { copy_to(params.values()); }
  /// Updates taken so far (optimization_step); restorable for checkpoints.
  [[nodiscard]] std::int64_t num_updates() const { return n_; }
  /// Restores the update count.
  void set_num_updates(std::int64_t n);
  /// The configuration.
  [[nodiscard]] const EmaConfig& config() const { return config_; }

 private:
  EmaConfig config_;
  std::int64_t n_ = 0;
  std::vector<float> shadow_;  // (n)
};

}  // namespace mimic::optim
