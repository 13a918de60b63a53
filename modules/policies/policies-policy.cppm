module;
#include <cstdint>
#include <memory>
#include <span>
#include <vector>
export module mimic.policies:policy;
import mimic.core;
import mimic.nn;
import :spec;

export namespace mimic::policies {

/// How act() chooses actions: draw from π(·|s), or the deterministic action (Gaussian mean,
/// per-dimension argmax bucket centre, or the MLP output).
enum class ActMode { sample, deterministic };

/// The one policy interface shared by the learners, evaluation, render and serve. All calls are
/// batched (one virtual call per batch, never per element); buffers grow only when a batch is
/// larger than any before, so steady-state calls do not allocate.
///
/// Observations and actions cross the interface in env units (normalisation, if the spec has it,
/// is applied inside). The network computes in float32 like the PyTorch references.
class Policy {
 public:
  virtual ~Policy() = default;
  Policy(const Policy&) = delete;
  Policy& operator=(const Policy&) = delete;

  /// The architecture (and fixed statistics) this policy was built from.
  [[nodiscard]] const PolicySpec& spec() const { return spec_; }
  /// Every trained parameter in one slab, under the handouts' state_dict names. Virtual so an
  /// adaptor (DiffusionActor) can expose the slab of the network it wraps; one call per batch.
  [[nodiscard]] virtual nn::ParamSet& params() { return params_; }
  /// Read-only parameters.
  [[nodiscard]] virtual const nn::ParamSet& params() const { return params_; }

  /// PyTorch default initialisation of every layer, in state_dict order.
  virtual void init(core::Rng& rng) = 0;

  /// actions (n x act_dim) for obs (n x obs_dim). In sample mode row i draws from rngs[i] only
  /// (rngs.size() == n), so a row's action does not depend on the batch it was computed in;
  /// deterministic mode ignores rngs. Non-finite network outputs propagate as NaN actions.
  virtual void act(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
                   std::span<core::Rng> rngs) = 0;

  /// True when act() carries per-row state from call to call (the diffusion policy's observation
  /// history and action-chunk queue). Callers must then keep row i bound to one env slot for the
  /// whole episode (a fixed batch of n rows, finished rows stepped through act_active), and call
  /// begin_episodes() whenever rows start episodes. Stateless policies (the default) need neither.
  [[nodiscard]] virtual bool stateful() const { return false; }

  /// Rows `rows` of an n-row batch start new episodes: a stateful policy forgets their history
  /// (and a call with a different n starts all rows afresh). Stateless policies ignore it.
  virtual void begin_episodes(int n, std::span<const int> rows) {
    (void)n;
    (void)rows;
  }

  /// act() on a fixed batch of n rows of which only those with active[i] != 0 act: the others get
  /// zero actions, keep their state and do not touch rngs[i]. The default gathers the active rows
  /// into one act() call (it allocates; stateless policies are better called with a dense batch).
  virtual void act_active(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
                          std::span<core::Rng> rngs, std::span<const std::uint8_t> active);

  /// log π(a|s) (n) in the policy's action space (after action normalisation when it is on).
  /// The deterministic MLP has no density and aborts (misuse).
  virtual void log_prob(std::span<const float> obs, std::span<const float> actions, int n, std::span<float> out) = 0;

  /// One training batch: returns the loss and accumulates (+=) its gradient into params().grads().
  /// With empty `weights` the loss is the BC loss (−mean log π, or MSE for the MLP); with weights
  /// (n) it is −mean_b w_b·log π(a_b|s_b) (policy gradient). Obs and actions are in env units.
  /// Returns NaN when the forward pass produced non-finite values (the caller must not step).
  virtual double loss_backward(std::span<const float> obs, std::span<const float> actions, int n,
                               std::span<const float> weights) = 0;

 protected:
  explicit Policy(PolicySpec spec) : spec_(std::move(spec)) {}
  /// Converts env observations to normalised float32 network inputs (n x obs_dim) in obs_scratch_.
  std::span<const float> prepare_obs(std::span<const double> obs, int n);
  /// Normalises float observations (n x obs_dim) into obs_scratch_ (a copy when normalisation is off).
  std::span<const float> prepare_obs(std::span<const float> obs, int n);
  /// Normalises actions (n x act_dim) into act_scratch_ when act_norm is on; otherwise returns them.
  std::span<const float> prepare_actions(std::span<const float> actions, int n);
  /// Writes network-space float actions (n x act_dim) to env-unit doubles.
  void emit_actions(std::span<const float> net_actions, int n, std::span<double> actions) const;

  PolicySpec spec_;
  nn::ParamSet params_;
  std::vector<float> obs_scratch_;  // (n x obs_dim)
  std::vector<float> act_scratch_;  // (n x act_dim)
};

/// Builds an untrained (zero-parameter) policy of `spec`; call init() or load weights next.
core::Expected<std::unique_ptr<Policy>> make_policy(const PolicySpec& spec);

}  // namespace mimic::policies
