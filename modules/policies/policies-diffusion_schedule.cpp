module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.policies;
import mimic.core;

namespace mimic::policies {

std::string_view beta_schedule_name(BetaSchedule kind) {
  return kind == BetaSchedule::linear ? "linear" : "squaredcos_cap_v2";
}

core::Expected<BetaSchedule> parse_beta_schedule(std::string_view name) {
  if (name == "linear") return BetaSchedule::linear;
  if (name == "squaredcos_cap_v2") return BetaSchedule::squaredcos_cap_v2;
  return core::make_error(core::ErrorCode::invalid_argument,
                          "unknown beta schedule '" + std::string(name) + "'; valid: linear, squaredcos_cap_v2");
}

std::string_view sampler_name(SamplerKind kind) { return kind == SamplerKind::ddpm ? "ddpm" : "ddim"; }

core::Expected<SamplerKind> parse_sampler(std::string_view name) {
  if (name == "ddpm") return SamplerKind::ddpm;
  if (name == "ddim") return SamplerKind::ddim;
  return core::make_error(core::ErrorCode::invalid_argument,
                          "unknown sampler '" + std::string(name) + "'; valid: ddpm, ddim");
}

NoiseSchedule make_schedule(BetaSchedule kind, int num_steps, bool clip_sample, double beta_start, double beta_end) {
  core::check(num_steps >= 2, "make_schedule: need at least 2 steps");
  NoiseSchedule s;
  s.kind = kind;
  s.num_steps = num_steps;
  s.clip_sample = clip_sample;
  const auto n = static_cast<std::size_t>(num_steps);
  s.betas.resize(n);
  if (kind == BetaSchedule::linear) {
    for (std::size_t i = 0; i < n; ++i)
      s.betas[i] = beta_start + (beta_end - beta_start) * static_cast<double>(i) / static_cast<double>(n - 1);
  } else {
    // diffusers betas_for_alpha_bar(alpha_transform_type="cosine") with max_beta 0.999.
    auto abar = [](double tau) {
      const double c = std::cos((tau + 0.008) / 1.008 * std::numbers::pi / 2.0);
      return c * c;
    };
    for (std::size_t i = 0; i < n; ++i) {
      const double t1 = static_cast<double>(i) / static_cast<double>(n);
      const double t2 = static_cast<double>(i + 1) / static_cast<double>(n);
      s.betas[i] = std::min(1.0 - abar(t2) / abar(t1), 0.999);
    }
  }
  s.alphas.resize(n);
  s.alpha_bars.resize(n);
  s.sqrt_ab.resize(n);
  s.sqrt_1mab.resize(n);
  double prod = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    s.alphas[i] = 1.0 - s.betas[i];
    prod *= s.alphas[i];
    s.alpha_bars[i] = prod;
    s.sqrt_ab[i] = static_cast<float>(std::sqrt(prod));
    s.sqrt_1mab[i] = static_cast<float>(std::sqrt(1.0 - prod));
  }
  return s;
}

void add_noise(const NoiseSchedule& s, std::span<float> out, std::span<const float> x0, std::span<const float> eps,
               std::span<const std::int32_t> t, int per_sample) {
  const std::size_t total = t.size() * static_cast<std::size_t>(per_sample);
  core::check(out.size() >= total && x0.size() >= total && eps.size() >= total, "add_noise: buffers too small");
  for (std::size_t i = 0; i < t.size(); ++i) {
    core::check(t[i] >= 0 && t[i] < s.num_steps, "add_noise: timestep out of range");
    const float a = s.sqrt_ab[static_cast<std::size_t>(t[i])];
    const float b = s.sqrt_1mab[static_cast<std::size_t>(t[i])];
    const std::size_t o = i * static_cast<std::size_t>(per_sample);
    for (int j = 0; j < per_sample; ++j) out[o + j] = a * x0[o + j] + b * eps[o + j];
  }
}

StepCoefs ddpm_coefs(const NoiseSchedule& s, DdpmVariant variant, int t) {
  core::check(t >= 0 && t < s.num_steps, "ddpm_coefs: timestep out of range");
  const auto i = static_cast<std::size_t>(t);
  const double beta = s.betas[i], alpha = s.alphas[i], ab = s.alpha_bars[i];
  StepCoefs c;
  c.sqrt_ab = static_cast<float>(std::sqrt(ab));
  c.sqrt_1mab = static_cast<float>(std::sqrt(1.0 - ab));
  if (variant == DdpmVariant::course) {
    c.c_x = static_cast<float>(1.0 / std::sqrt(alpha));
    c.c_eps = static_cast<float>(beta / std::sqrt(1.0 - ab) / std::sqrt(alpha));
    c.sigma = t > 0 ? static_cast<float>(std::sqrt(beta)) : 0.0f;
  } else {
    const double ab_prev = t > 0 ? s.alpha_bars[i - 1] : 1.0;
    const double beta_t = 1.0 - ab / ab_prev;
    const double alpha_t = ab / ab_prev;
    c.c_x0 = static_cast<float>(std::sqrt(ab_prev) * beta_t / (1.0 - ab));
    c.c_x = static_cast<float>(std::sqrt(alpha_t) * (1.0 - ab_prev) / (1.0 - ab));
    const double var = std::max((1.0 - ab_prev) / (1.0 - ab) * beta_t, 1e-20);
    c.sigma = t > 0 ? static_cast<float>(std::sqrt(var)) : 0.0f;
  }
  return c;
}

void ddpm_step(const StepCoefs& c, DdpmVariant variant, bool clip, std::span<const float> eps_hat, std::span<float> x,
               std::span<const float> z) {
  const std::size_t n = x.size();
  core::check(eps_hat.size() >= n, "ddpm_step: eps_hat smaller than x");
  core::check(c.sigma == 0.0f || z.size() >= n, "ddpm_step: z smaller than x");
  if (variant == DdpmVariant::course) {
    // μ = (x − β/√(1−ᾱ)·ε̂)/√α, folded into two coefficients.
    for (std::size_t i = 0; i < n; ++i) x[i] = c.c_x * x[i] - c.c_eps * eps_hat[i];
  } else {
    const float inv = 1.0f / c.sqrt_ab;
    for (std::size_t i = 0; i < n; ++i) {
      float x0 = (x[i] - c.sqrt_1mab * eps_hat[i]) * inv;
      if (clip) x0 = std::clamp(x0, -1.0f, 1.0f);
      x[i] = c.c_x0 * x0 + c.c_x * x[i];
    }
  }
  if (c.sigma > 0.0f)
    for (std::size_t i = 0; i < n; ++i) x[i] += c.sigma * z[i];
}

void ddpm_step(const NoiseSchedule& s, DdpmVariant variant, int t, std::span<const float> eps_hat, std::span<float> x,
               std::span<const float> z) {
  ddpm_step(ddpm_coefs(s, variant, t), variant, s.clip_sample, eps_hat, x, z);
}

std::vector<int> ddim_timesteps(int num_train_steps, int num_sampling_steps) {
  core::check(num_sampling_steps >= 1 && num_sampling_steps <= num_train_steps,
              "ddim_timesteps: need 1 <= sampling steps <= training steps");
  const int ratio = num_train_steps / num_sampling_steps;
  std::vector<int> ts(static_cast<std::size_t>(num_sampling_steps));
  for (int k = 0; k < num_sampling_steps; ++k) ts[static_cast<std::size_t>(k)] = (num_sampling_steps - 1 - k) * ratio;
  return ts;
}

StepCoefs ddim_coefs(const NoiseSchedule& s, int t, int t_prev) {
  core::check(t >= 0 && t < s.num_steps && t_prev >= -1 && t_prev < t, "ddim_coefs: bad timestep pair");
  const double ab = s.alpha_bars[static_cast<std::size_t>(t)];
  const double ab_prev = t_prev >= 0 ? s.alpha_bars[static_cast<std::size_t>(t_prev)] : 1.0;
  StepCoefs c;
  c.sqrt_ab = static_cast<float>(std::sqrt(ab));
  c.sqrt_1mab = static_cast<float>(std::sqrt(1.0 - ab));
  c.c_x0 = static_cast<float>(std::sqrt(ab_prev));
  c.sqrt_1mab_prev = static_cast<float>(std::sqrt(1.0 - ab_prev));
  return c;
}

void ddim_step(const StepCoefs& c, bool clip, std::span<const float> eps_hat, std::span<float> x) {
  const std::size_t n = x.size();
  core::check(eps_hat.size() >= n, "ddim_step: eps_hat smaller than x");
  const float inv_ab = 1.0f / c.sqrt_ab;
  const float inv_1mab = 1.0f / c.sqrt_1mab;
  for (std::size_t i = 0; i < n; ++i) {
    float x0 = (x[i] - c.sqrt_1mab * eps_hat[i]) * inv_ab;
    float e = eps_hat[i];
    if (clip) {
      x0 = std::clamp(x0, -1.0f, 1.0f);
      // The noise consistent with the clamped x̂₀ (diffusers recomputes pred_epsilon the same way).
      e = (x[i] - c.sqrt_ab * x0) * inv_1mab;
    }
    x[i] = c.c_x0 * x0 + c.sqrt_1mab_prev * e;
  }
}

SamplerPlan make_plan(const NoiseSchedule& s, SamplerKind kind, DdpmVariant variant, int ddim_steps) {
  SamplerPlan p;
  p.kind = kind;
  p.variant = variant;
  p.clip = s.clip_sample;
  if (kind == SamplerKind::ddpm) {
    for (int t = s.num_steps - 1; t >= 0; --t) {
      p.timesteps.push_back(t);
      p.coefs.push_back(ddpm_coefs(s, variant, t));
    }
  } else {
    p.timesteps = ddim_timesteps(s.num_steps, ddim_steps);
    for (std::size_t k = 0; k < p.timesteps.size(); ++k) {
      const int prev = k + 1 < p.timesteps.size() ? p.timesteps[k + 1] : -1;
      p.coefs.push_back(ddim_coefs(s, p.timesteps[k], prev));
    }
  }
  return p;
}

void plan_step(const SamplerPlan& plan, int k, std::span<const float> eps_hat, std::span<float> x,
               std::span<const float> z) {
  const StepCoefs& c = plan.coefs[static_cast<std::size_t>(k)];
  if (plan.kind == SamplerKind::ddpm)
    ddpm_step(c, plan.variant, plan.clip, eps_hat, x, z);
  else
    ddim_step(c, plan.clip, eps_hat, x);
}

}  // namespace mimic::policies
