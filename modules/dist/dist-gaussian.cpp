module;
#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <string>
module mimic.dist;

import mimic.core;

namespace mimic::dist {

namespace {
constexpr double kHalfLog2Pi = 0.91893853320467274178;  // ½ ln 2π

void check_view(const GaussianView& g, const char* op) {
  if (!(g.mean != nullptr && g.log_std != nullptr && g.batch > 0 && g.dim > 0 && g.ld >= g.dim)) [[unlikely]]
    core::fail(std::string(op) + ": invalid GaussianView");
}

void check_size(std::size_t got, std::size_t want, const char* what, const char* op, int batch, int cols) {
  if (!(got == want)) [[unlikely]]
    core::fail(std::string(op) + ": " + what + " has " + std::to_string(got) + " floats, expected (" +
               std::to_string(batch) + " x " + std::to_string(cols) + ")");
}

float clamped(float ls, const GaussianConfig& c) {
  return c.clamp_log_std ? std::clamp(ls, c.log_std_min, c.log_std_max) : ls;
}

// ln σ as torch computes it from σ: scale.log(); exactly logσ when no epsilon is added.
double log_sigma(float ls_clamped, float sigma, const GaussianConfig& c) {
  return c.std_eps == 0.0f ? static_cast<double>(ls_clamped) : std::log(static_cast<double>(sigma));
}
}  // namespace

GaussianView split_mean_log_std(std::span<const float> out, int batch, int dim) {
  check_size(out.size(), static_cast<std::size_t>(batch) * 2 * dim, "out", "split_mean_log_std", batch, 2 * dim);
  return GaussianView{out.data(), out.data() + dim, batch, dim, 2 * dim};
}

float gaussian_std(float raw_log_std, const GaussianConfig& config) {
  return std::exp(clamped(raw_log_std, config)) + config.std_eps;
}

bool gaussian_sample(std::span<float> actions, const GaussianView& g, const GaussianConfig& config, core::Rng& rng) {
  check_view(g, "gaussian_sample");
  check_size(actions.size(), static_cast<std::size_t>(g.batch) * g.dim, "actions", "gaussian_sample", g.batch, g.dim);
  float bad = 0.0f;
  for (int b = 0; b < g.batch; ++b)
    for (int j = 0; j < g.dim; ++j) {
      const float mu = g.mean[b * g.ld + j];
      const float sigma = gaussian_std(g.log_std[b * g.ld + j], config);
      const float a = mu + sigma * static_cast<float>(rng.normal());
      actions[b * g.dim + j] = a;
      bad += a * 0.0f;
    }
  return bad == 0.0f;
}

void gaussian_mode(std::span<float> actions, const GaussianView& g) {
  check_view(g, "gaussian_mode");
  check_size(actions.size(), static_cast<std::size_t>(g.batch) * g.dim, "actions", "gaussian_mode", g.batch, g.dim);
  for (int b = 0; b < g.batch; ++b)
    for (int j = 0; j < g.dim; ++j) actions[b * g.dim + j] = g.mean[b * g.ld + j];
}

void gaussian_log_prob(std::span<float> log_prob, const GaussianView& g, std::span<const float> actions,
                       const GaussianConfig& config) {
  check_view(g, "gaussian_log_prob");
  check_size(actions.size(), static_cast<std::size_t>(g.batch) * g.dim, "actions", "gaussian_log_prob", g.batch, g.dim);
  check_size(log_prob.size(), static_cast<std::size_t>(g.batch), "log_prob", "gaussian_log_prob", g.batch, 1);
  for (int b = 0; b < g.batch; ++b) {
    double sum = 0.0;
    for (int j = 0; j < g.dim; ++j) {
      const float ls = clamped(g.log_std[b * g.ld + j], config);
      const float sigma = std::exp(ls) + config.std_eps;
      const double d = static_cast<double>(actions[b * g.dim + j]) - g.mean[b * g.ld + j];
      sum += -d * d / (2.0 * static_cast<double>(sigma) * sigma) - log_sigma(ls, sigma, config) - kHalfLog2Pi;
    }
    log_prob[b] = static_cast<float>(sum);
  }
}

void gaussian_entropy(std::span<float> entropy, const GaussianView& g, const GaussianConfig& config) {
  check_view(g, "gaussian_entropy");
  check_size(entropy.size(), static_cast<std::size_t>(g.batch), "entropy", "gaussian_entropy", g.batch, 1);
  for (int b = 0; b < g.batch; ++b) {
    double sum = 0.0;
    for (int j = 0; j < g.dim; ++j) {
      const float ls = clamped(g.log_std[b * g.ld + j], config);
      const float sigma = std::exp(ls) + config.std_eps;
      sum += 0.5 + kHalfLog2Pi + log_sigma(ls, sigma, config);
    }
    entropy[b] = static_cast<float>(sum);
  }
}

float gaussian_nll_forward_backward(std::span<float> d_out, std::span<const float> out, std::span<const float> actions,
                                    int batch, int dim, const GaussianConfig& config) {
  const char* op = "gaussian_nll_forward_backward";
  if (!(batch > 0 && dim > 0)) [[unlikely]]
    core::fail(std::string(op) + ": batch and dim must be positive");
  check_size(out.size(), static_cast<std::size_t>(batch) * 2 * dim, "out", op, batch, 2 * dim);
  check_size(actions.size(), static_cast<std::size_t>(batch) * dim, "actions", op, batch, dim);
  check_size(d_out.size(), static_cast<std::size_t>(batch) * 2 * dim, "d_out", op, batch, 2 * dim);
  // L = (1/B) Σ_b Σ_j [(a−μ)²/(2σ²) + ln σ + ½ ln 2π], σ = exp(c) + ε, c = clamp(logσ).
  // dL/dμ = −(a−μ)/(σ² B); dL/dσ = (1/σ − (a−μ)²/σ³)/B; dσ/dc = exp(c); dc/dlogσ = 1 inside the clamp.
  const double inv_b = 1.0 / batch;
  double sum = 0.0;
  for (int b = 0; b < batch; ++b) {
    const float* row = out.data() + static_cast<std::size_t>(b) * 2 * dim;
    float* drow = d_out.data() + static_cast<std::size_t>(b) * 2 * dim;
    for (int j = 0; j < dim; ++j) {
      const float raw = row[dim + j];
      const float ls = clamped(raw, config);
      const float e = std::exp(ls);
      const float sigma = e + config.std_eps;
      const float diff = actions[static_cast<std::size_t>(b) * dim + j] - row[j];
      const float inv_var = 1.0f / (sigma * sigma);
      sum += static_cast<double>(diff) * diff * 0.5 * inv_var + log_sigma(ls, sigma, config) + kHalfLog2Pi;
      const bool pass = !config.clamp_log_std || (raw >= config.log_std_min && raw <= config.log_std_max);
      drow[j] = static_cast<float>(-diff * inv_var * inv_b);
      const float dsigma = (1.0f / sigma - diff * diff * inv_var / sigma);
      drow[dim + j] = pass ? static_cast<float>(dsigma * e * inv_b) : 0.0f;
    }
  }
  return static_cast<float>(sum * inv_b);
}

}  // namespace mimic::dist
