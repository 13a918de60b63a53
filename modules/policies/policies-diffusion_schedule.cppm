module;
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>
export module mimic.policies:diffusion_schedule;
import mimic.core;

// DDPM / DDIM scheduler maths (docs/algorithms.md §6.2). Tables are computed in double and the per-step
// coefficients cast to float once, so a sampling step is a handful of fused multiply-adds.
export namespace mimic::policies {

/// β schedule families: 579's linear (1e-4 … 0.02) and diffusers' squaredcos_cap_v2.
enum class BetaSchedule { linear, squaredcos_cap_v2 };

/// Which reverse step a DDPM sampler takes: 579's (A) σ² = β, no clipping, or diffusers'
/// DDPMScheduler.step (B) with x̂₀ clipped to [−1, 1] and the posterior ("fixed_small") variance.
enum class DdpmVariant { course, diffusers };

/// The sampler used at inference.
enum class SamplerKind { ddpm, ddim };

/// "linear" / "squaredcos_cap_v2".
std::string_view beta_schedule_name(BetaSchedule kind);
/// Parses a β schedule name; the error lists the valid ones.
core::Expected<BetaSchedule> parse_beta_schedule(std::string_view name);
/// "ddpm" / "ddim".
std::string_view sampler_name(SamplerKind kind);
/// Parses a sampler name; the error lists the valid ones.
core::Expected<SamplerKind> parse_sampler(std::string_view name);

/// Per-step float coefficients of one reverse step (whatever sampler built them).
struct StepCoefs {
  float c_x = 0;             // course: 1/√α_t; diffusers: coefficient of x_t in μ; ddim: unused
  float c_eps = 0;           // course: β_t/(√α_t·√(1−ᾱ_t)) (so μ = c_x·x − c_eps·ε̂)
  float c_x0 = 0;            // diffusers: coefficient of x̂₀ in μ; ddim: √ᾱ_{τ'}
  float sigma = 0;           // noise std added (0 at the last step)
  float sqrt_ab = 0;         // √ᾱ_t (x̂₀ reconstruction)
  float sqrt_1mab = 0;       // √(1−ᾱ_t)
  float sqrt_1mab_prev = 0;  // ddim: √(1−ᾱ_{τ'})
};

/// A discrete diffusion schedule with T training steps (index t ∈ {0, …, T−1}).
struct NoiseSchedule {
  BetaSchedule kind = BetaSchedule::linear;
  int num_steps = 100;             // T
  bool clip_sample = false;        // clamp x̂₀ to [−1, 1] (diffusers clip_sample, range 1)
  std::vector<double> betas;       // (T) β_t
  std::vector<double> alphas;      // (T) α_t = 1 − β_t
  std::vector<double> alpha_bars;  // (T) ᾱ_t = Π_{i≤t} α_i
  std::vector<float> sqrt_ab;      // (T) √ᾱ_t as float (forward noising)
  std::vector<float> sqrt_1mab;    // (T) √(1−ᾱ_t) as float
};

/// Builds the tables. linear: β_i = linspace(beta_start, beta_end, T)[i] (torch.linspace);
/// squaredcos_cap_v2: ᾱ(τ) = cos²((τ + 0.008)/1.008 · π/2), β_i = min(1 − ᾱ((i+1)/T)/ᾱ(i/T), 0.999).
NoiseSchedule make_schedule(BetaSchedule kind, int num_steps = 100, bool clip_sample = false, double beta_start = 1e-4,
                            double beta_end = 0.02);

/// Forward noising for n samples of `per_sample` floats: out = √ᾱ_{t_i}·x0 + √(1−ᾱ_{t_i})·ε.
void add_noise(const NoiseSchedule& s, std::span<float> out, std::span<const float> x0, std::span<const float> eps,
               std::span<const std::int32_t> t, int per_sample);

/// The coefficients of DDPM step t (docs/algorithms.md §6.2 (A) or (B)).
StepCoefs ddpm_coefs(const NoiseSchedule& s, DdpmVariant variant, int t);
/// One DDPM reverse step in place on x (count floats), given ε̂ and standard normals z (ignored at
/// t = 0, may be empty then). The diffusers variant clamps x̂₀ when s.clip_sample.
void ddpm_step(const NoiseSchedule& s, DdpmVariant variant, int t, std::span<const float> eps_hat, std::span<float> x,
               std::span<const float> z);
/// ddpm_step with precomputed coefficients (the sampling loop's form; no table lookups).
void ddpm_step(const StepCoefs& c, DdpmVariant variant, bool clip, std::span<const float> eps_hat, std::span<float> x,
               std::span<const float> z);

/// DDIM "leading" timesteps τ_k = k·(T/K), k = K−1 … 0 (K = 10 → 90, 80, …, 0); T/K is integer
/// division as in diffusers. 1 ≤ K ≤ T.
std::vector<int> ddim_timesteps(int num_train_steps, int num_sampling_steps);
/// The coefficients of the DDIM step τ → τ' (τ' = −1 means the last step, ᾱ_{τ'} = 1).
StepCoefs ddim_coefs(const NoiseSchedule& s, int t, int t_prev);
/// One deterministic DDIM step (η = 0) in place: x̂₀ from ε̂ (clamped when s.clip_sample), the
/// noise consistent with x̂₀, then x_{τ'} = √ᾱ_{τ'}·x̂₀ + √(1−ᾱ_{τ'})·ε'.
void ddim_step(const StepCoefs& c, bool clip, std::span<const float> eps_hat, std::span<float> x);

/// A precomputed reverse trajectory: the timesteps fed to the network and each step's coefficients.
struct SamplerPlan {
  SamplerKind kind = SamplerKind::ddpm;
  DdpmVariant variant = DdpmVariant::course;
  bool clip = false;
  std::vector<int> timesteps;    // (steps) in the order they run (descending)
  std::vector<StepCoefs> coefs;  // (steps)
};

/// DDPM over every training step (T−1 … 0), or DDIM with `ddim_steps` leading steps.
SamplerPlan make_plan(const NoiseSchedule& s, SamplerKind kind, DdpmVariant variant, int ddim_steps = 10);
/// Applies step k of `plan` in place (z: standard normals of x's size, used only when σ > 0).
void plan_step(const SamplerPlan& plan, int k, std::span<const float> eps_hat, std::span<float> x,
               std::span<const float> z);

}  // namespace mimic::policies
