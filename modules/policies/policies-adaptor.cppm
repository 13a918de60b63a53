module;
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>
export module mimic.policies:adaptor;
import mimic.core;
import mimic.nn;
import mimic.checkpoint;
import :spec;
import :policy;
import :diffusion_policy;

// The diffusion policy on the shared Policy interface, and its checkpoint format. Evaluation,
// render, serve, export and embedding code load any checkpoint with from_checkpoint() and drive
// it through Policy; only training needs the diffusion learner.
export namespace mimic::policies {

/// A DiffusionPolicy behind Policy (spec().kind == PolicyKind::diffusion). It is stateful: every
/// row keeps its observation history and the rest of its action chunk between act() calls, so a
/// caller keeps row i bound to one env for the episode and calls begin_episodes() at its start
/// (rollout() and evaluate() do). act() re-plans all rows whose chunk is used up in one batched
/// sampling call. ActMode::deterministic draws the sampler's noise from a fixed stream per row,
/// restarted at every episode, so an episode is a function of its observations alone (there is
/// no single "mean" chunk of a diffusion policy; DDIM with η = 0 is the closest); sample mode
/// draws from rngs[i]. log_prob and loss_backward abort (misuse): there is no tractable density,
/// and training goes through mimic.learners.diffusion on windows, not single (s, a) pairs.
class DiffusionActor final : public Policy {
 public:
  /// Wraps a built (and usually loaded) diffusion policy.
  explicit DiffusionActor(std::unique_ptr<DiffusionPolicy> policy);
  /// Builds an untrained one (zero parameters) of `spec`; validate(spec) first.
  explicit DiffusionActor(const DiffusionSpec& spec);

  /// The wrapped policy (sampler choice, bf16, sample_chunks).
  [[nodiscard]] DiffusionPolicy& diffusion() { return *policy_; }
  /// The wrapped policy, read-only.
  [[nodiscard]] const DiffusionPolicy& diffusion() const { return *policy_; }

  /// The U-Net's slab (mutable access marks the packed inference weights stale).
  [[nodiscard]] nn::ParamSet& params() override { return policy_->params(); }
  /// The U-Net's slab, read-only.
  [[nodiscard]] const nn::ParamSet& params() const override { return policy_->params(); }
  void init(core::Rng& rng) override { policy_->init(rng); }
  /// All n rows act (see act_active).
  void act(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
           std::span<core::Rng> rngs) override;
  /// Rows with active[i] == 0 are skipped: no observation queued, nothing planned, action 0.
  void act_active(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
                  std::span<core::Rng> rngs, std::span<const std::uint8_t> active) override;
  [[nodiscard]] bool stateful() const override { return true; }
  /// Clears the rows' histories and chunks (all rows when n differs from the last batch).
  void begin_episodes(int n, std::span<const int> rows) override;
  /// Aborts: a diffusion policy has no tractable log-density.
  void log_prob(std::span<const float> obs, std::span<const float> actions, int n, std::span<float> out) override;
  /// Aborts: train with mimic.learners.diffusion (windows of T_o observations and T_p actions).
  double loss_backward(std::span<const float> obs, std::span<const float> actions, int n,
                       std::span<const float> weights) override;

 private:
  void ensure_rows(int n);
  std::unique_ptr<DiffusionPolicy> policy_;
  int n_ = -1;                       // rows of the current batch (-1 = none yet)
  std::vector<core::Rng> det_rngs_;  // (n) deterministic mode's per-row noise streams
  std::vector<std::uint8_t> all_;    // (n) all ones, for act()
};

/// The DiffusionSpec as the checkpoint's architecture JSON ({"kind": "diffusion", ...}; the
/// min–max statistics travel as normalisation tensors).
std::string diffusion_spec_to_json(const DiffusionSpec& spec);
/// Parses diffusion_spec_to_json output (without statistics); errors name the bad field.
core::Expected<DiffusionSpec> diffusion_spec_from_json(std::string_view json);
/// True when a checkpoint's architecture says "kind": "diffusion".
[[nodiscard]] bool is_diffusion_checkpoint(const checkpoint::Checkpoint& ckpt);

/// A diffusion checkpoint: the evaluation weights (EMA when trained with it) under the reference
/// state_dict names, `raw` weights (the slab before EMA) beside them as "raw.<name>" when given
/// (MS-DP saves agent and ema_agent), the min–max statistics as "state.min", "state.max",
/// "action.min", "action.max", the spec as JSON, and `metadata` plus "algo" = "diffusion".
checkpoint::Checkpoint diffusion_to_checkpoint(const DiffusionPolicy& policy, std::span<const float> raw = {},
                                               const std::map<std::string, std::string>& metadata = {});
/// Rebuilds the policy (evaluation weights; "raw.*" are ignored); errors (ErrorCode::corrupt /
/// mismatch) name the first bad entry.
core::Expected<std::unique_ptr<DiffusionPolicy>> diffusion_from_checkpoint(const checkpoint::Checkpoint& ckpt);

}  // namespace mimic::policies
