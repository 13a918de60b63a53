module;
#include <span>
export module mimic.dist:gaussian;

import mimic.core;

export namespace mimic::dist {

/// How raw network outputs become a diagonal Gaussian. The defaults are 579's PolicyGaussian
/// (logσ = clamp(logσ, −5, 2), σ = exp(logσ) + 1e-8); 571's RLPolicy is {clamp false, std_eps 0}.
struct GaussianConfig {
  bool clamp_log_std = true;
  float log_std_min = -5.0f;
  float log_std_max = 2.0f;
  float std_eps = 1e-8f;  // added to exp(logσ)
};

/// A batch of diagonal Gaussians read from network outputs: row b has `dim` means at mean + b·ld and
/// `dim` raw log-stds at log_std + b·ld. A trunk output (batch x 2·dim) laid out [μ | logσ] is
/// split_mean_log_std(out, batch, dim).
struct GaussianView {
  const float* mean = nullptr;     // (batch x dim), row stride ld
  const float* log_std = nullptr;  // (batch x dim), row stride ld, before the clamp
  int batch = 0;
  int dim = 0;
  int ld = 0;
};

/// Views a (batch x 2·dim) output as [μ | logσ] per row; checks the size.
GaussianView split_mean_log_std(std::span<const float> out, int batch, int dim);

/// σ for one raw log-std under `config`.
float gaussian_std(float raw_log_std, const GaussianConfig& config);

/// actions (batch x dim) = μ + σ·ε with ε ~ N(0, 1) from `rng` (row-major order of draws).
/// Returns false when any sample is NaN or ±Inf.
bool gaussian_sample(std::span<float> actions, const GaussianView& g, const GaussianConfig& config, core::Rng& rng);
/// The mean action (deterministic acting): actions (batch x dim) = μ.
void gaussian_mode(std::span<float> actions, const GaussianView& g);
/// log_prob (batch) = Σ_dims [−(a−μ)²/(2σ²) − ln σ − ½ ln 2π] (Independent(Normal, 1)).
void gaussian_log_prob(std::span<float> log_prob, const GaussianView& g, std::span<const float> actions,
                       const GaussianConfig& config);
/// entropy (batch) = Σ_dims [½ + ½ ln 2π + ln σ].
void gaussian_entropy(std::span<float> entropy, const GaussianView& g, const GaussianConfig& config);

/// Fused Gaussian NLL train path: returns −mean_b log π(a_b | s_b) over the batch and writes its
/// gradient into d_out (batch x 2·dim, [dμ | dlogσ_raw], overwrites): the clamp passes gradient only
/// inside [min, max] (inclusive, like torch.clamp). `out` is the trunk output (batch x 2·dim).
float gaussian_nll_forward_backward(std::span<float> d_out, std::span<const float> out, std::span<const float> actions,
                                    int batch, int dim, const GaussianConfig& config);

}  // namespace mimic::dist
