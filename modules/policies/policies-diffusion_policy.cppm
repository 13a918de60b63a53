module;
#include <cstdint>
#include <span>
#include <string>
#include <vector>
export module mimic.policies:diffusion_policy;
import mimic.core;
import mimic.nn;
import :diffusion_schedule;
import :unet;

// The diffusion policy (docs/algorithms.md §6.4): a ConditionalUnet1D ε-predictor, a noise schedule, and
// per-env observation queues and action chunks. Acting is batched: every env that needs a new
// chunk at this step is denoised in one network call per denoising step.
export namespace mimic::policies {

/// FIFO of the last T_o observations of each env (579 add_obs: an empty queue is filled by
/// repeating the observation it receives first; MS-DP FrameStack does the same on reset).
class ObsQueue {
 public:
  ObsQueue() = default;
  /// Queues for n_envs envs of obs_dim with horizon T_o, all empty (the only allocation).
  ObsQueue(int n_envs, int obs_dim, int horizon);
  /// Appends obs (obs_dim) to env i's queue, dropping the oldest entry.
  void add(int i, std::span<const float> obs);
  /// Empties env i's queue.
  void clear(int i) { len_[static_cast<std::size_t>(i)] = 0; }
  /// Env i's stack, oldest first (horizon x obs_dim).
  [[nodiscard]] std::span<const float> stack(int i) const;
  /// Entries env i holds (0 or horizon).
  [[nodiscard]] int size(int i) const { return len_[static_cast<std::size_t>(i)]; }

 private:
  int obs_dim_ = 0, horizon_ = 0;
  std::vector<float> data_;  // (n_envs x horizon x obs_dim)
  std::vector<int> len_;     // (n_envs)
};

/// Everything that defines a diffusion policy (saved with its checkpoint).
struct DiffusionSpec {
  int obs_dim = 0;
  int act_dim = 0;
  int obs_horizon = 2;     // T_o
  int pred_horizon = 16;   // T_p (divisible by 2^(levels−1))
  int action_horizon = 8;  // T_a; T_o + T_a − 1 ≤ T_p
  int embed_dim = 64;
  std::vector<int> down_dims = {64, 128, 256};
  int kernel = 5;
  int groups = 8;
  int num_train_steps = 100;  // T
  BetaSchedule schedule = BetaSchedule::squaredcos_cap_v2;
  bool clip_sample = true;                       // clamp x̂₀ (diffusers); the course does not
  DdpmVariant variant = DdpmVariant::diffusers;  // reverse step of the DDPM sampler
  // Per-dimension min–max normalisation to [−1, 1] (579): n = 2(x − min)/(max − min) − 1, with
  // max already including the reference's +1e-6. Empty vectors: no normalisation (MS-DP).
  std::vector<float> obs_min, obs_max;  // (obs_dim) or empty
  std::vector<float> act_min, act_max;  // (act_dim) or empty
};

/// Checks sizes and horizons; the error names the field.
core::Expected<void> validate(const DiffusionSpec& spec);
/// The U-Net configuration of a spec (input = act_dim, global cond = obs_horizon · obs_dim).
UnetConfig unet_config(const DiffusionSpec& spec);
/// One line such as "diffusion unet[64,128,256] E64 To2 Tp16 Ta8 squaredcos_cap_v2 clip".
std::string describe(const DiffusionSpec& spec);

/// Fits min–max statistics (max + 1e-6, as the 579 dataset does) to rows (n x dim).
void fit_min_max(std::span<const float> rows, int dim, std::vector<float>& lo, std::vector<float>& hi);

/// A diffusion policy: network, sampler and per-env acting state.
class DiffusionPolicy {
 public:
  /// Builds the network (zero parameters); aborts on an invalid spec (validate first).
  explicit DiffusionPolicy(const DiffusionSpec& spec);
  /// PyTorch default initialisation.
  void init(core::Rng& rng) {
    net_.init(rng);
    dirty_ = true;
  }

  /// The spec.
  [[nodiscard]] const DiffusionSpec& spec() const { return spec_; }
  /// The network (mutable access marks the packed inference weights stale).
  [[nodiscard]] ConditionalUnet1D& net() {
    dirty_ = true;
    return net_;
  }
  /// The network, read-only.
  [[nodiscard]] const ConditionalUnet1D& net() const { return net_; }
  /// The parameters (one slab); mutable access marks the packed inference weights stale, so the
  /// next sample_chunks re-packs them.
  [[nodiscard]] nn::ParamSet& params() {
    dirty_ = true;
    return net_.params();
  }
  /// The parameters, read-only.
  [[nodiscard]] const nn::ParamSet& params() const { return net_.params(); }
  /// The training noise schedule.
  [[nodiscard]] const NoiseSchedule& schedule() const { return schedule_; }

  /// Chooses the sampler used by sample_chunks and act: DDPM over all T steps, or DDIM with
  /// `steps` leading steps.
  void set_sampler(SamplerKind kind, int steps = 10);
  /// Samples with bfloat16 weights (UnetInfer::prepare's bf16 path) when `on`; float32 otherwise.
  void set_bf16(bool on) {
    bf16_ = on;
    dirty_ = true;
  }
  /// The current sampler plan.
  [[nodiscard]] const SamplerPlan& plan() const { return plan_; }

  /// Denoises n chunks at once: cond (n x T_o·obs_dim, normalised) → out (n x T_p x act_dim,
  /// normalised). Row i draws its initial and per-step noise from rngs[i] only. One network
  /// call per denoising step; no allocation once sized for n (reserve or an earlier call).
  void sample_chunks(std::span<const float> cond, int n, std::span<float> out, std::span<core::Rng> rngs);
  /// Sizes every buffer for n chunks (allocates only when growing).
  void reserve(int n);

  /// Clears every env's observation queue and chunk (episode starts) for n_envs envs.
  void reset(int n_envs);
  /// Clears env i's queue and chunk: its next act() starts a new history.
  void reset_env(int i);
  /// actions (n x act_dim, env units) for the current obs (n x obs_dim, env units). Pushes obs
  /// into each env's queue (an empty queue is filled with T_o copies), re-plans every env whose
  /// chunk is used up — all of them in one batched sampling call — and returns each env's next
  /// chunk action x[T_o − 1 + k]. Envs with active[i] == 0 (when `active` is given) are skipped:
  /// no observation is queued, nothing is planned and their action row is 0.
  void act(std::span<const double> obs, int n, std::span<double> actions, std::span<core::Rng> rngs,
           std::span<const std::uint8_t> active = {});
  /// The observation queues act() conditions on (normalised).
  [[nodiscard]] const ObsQueue& queue() const { return queue_; }
  /// Chunks sampled by act() so far (for tests and logs).
  [[nodiscard]] std::int64_t chunks_sampled() const { return chunks_sampled_; }
  /// Network calls made by act() so far.
  [[nodiscard]] std::int64_t network_calls() const { return network_calls_; }

  /// Normalises observation rows in place (no-op without statistics).
  void normalize_obs(std::span<float> rows) const;
  /// Normalises action rows in place (no-op without statistics).
  void normalize_actions(std::span<float> rows) const;
  /// Inverse of normalize_actions, in place.
  void unnormalize_actions(std::span<float> rows) const;

 private:
  DiffusionSpec spec_;
  ConditionalUnet1D net_;
  NoiseSchedule schedule_;
  SamplerPlan plan_;
  UnetInfer infer_;
  bool dirty_ = true;  // weights changed since the last pack
  bool bf16_ = false;
  int cap_ = 0;
  std::vector<float> x_, eps_, z_;  // (cap x T_p x A)
  std::vector<std::int32_t> tbuf_;  // (1)
  // Acting state, per env.
  int n_envs_ = 0;
  ObsQueue queue_;                    // normalised observations
  std::vector<float> chunk_;          // (n_envs x T_a x act_dim) env units
  std::vector<int> chunk_pos_;        // (n_envs) next action index; T_a = used up
  std::vector<int> plan_rows_;        // (n_envs) envs re-planning this step
  std::vector<float> cond_;           // (n_envs x T_o·obs_dim)
  std::vector<float> chunks_out_;     // (n_envs x T_p x A)
  std::vector<core::Rng> plan_rngs_;  // (n_envs) copies of the planning envs' generators
  std::int64_t chunks_sampled_ = 0;
  std::int64_t network_calls_ = 0;
};

}  // namespace mimic::policies
