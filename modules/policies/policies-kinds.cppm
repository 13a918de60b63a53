module;
#include <memory>
#include <span>
#include <vector>
export module mimic.policies:kinds;
import mimic.core;
import mimic.nn;
import :spec;
import :policy;

export namespace mimic::policies {

/// Deterministic MLP a = trunk(s), trained by MSE (571 BCPolicy; no output squashing).
class MlpPolicy final : public Policy {
 public:
  /// Adds "trunk.{0,2,…}" = mlp(obs_dim, hidden, act_dim, depth) (zeros).
  explicit MlpPolicy(const PolicySpec& spec);
  void init(core::Rng& rng) override;
  void act(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
           std::span<core::Rng> rngs) override;
  void log_prob(std::span<const float> obs, std::span<const float> actions, int n, std::span<float> out) override;
  double loss_backward(std::span<const float> obs, std::span<const float> actions, int n,
                       std::span<const float> weights) override;

 private:
  nn::MlpWorkspace& workspace(int n);
  nn::Mlp trunk_;
  std::unique_ptr<nn::MlpWorkspace> ws_;
  std::vector<float> out_;   // (n x act_dim)
  std::vector<float> dout_;  // (n x act_dim)
};

/// Diagonal Gaussian MLP: trunk(s) = [μ | logσ] with a state-dependent log-std (579 PolicyGaussian;
/// with {clamp off, std_eps 0} 571 RLPolicy). No tanh: samples are unbounded (the env clamps).
class GaussianPolicy final : public Policy {
 public:
  /// Adds "trunk.{0,2,…}" = mlp(obs_dim, hidden, 2·act_dim, depth) (zeros).
  explicit GaussianPolicy(const PolicySpec& spec);
  void init(core::Rng& rng) override;
  void act(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
           std::span<core::Rng> rngs) override;
  void log_prob(std::span<const float> obs, std::span<const float> actions, int n, std::span<float> out) override;
  double loss_backward(std::span<const float> obs, std::span<const float> actions, int n,
                       std::span<const float> weights) override;

 private:
  nn::MlpWorkspace& workspace(int n);
  nn::Mlp trunk_;
  std::unique_ptr<nn::MlpWorkspace> ws_;
  std::vector<float> out_;          // (n x 2·act_dim)
  std::vector<float> dout_;         // (n x 2·act_dim)
  std::vector<float> net_actions_;  // (n x act_dim)
};

/// Autoregressive discretised policy (579 PolicyAutoRegressiveModel, docs/algorithms.md §5): per action
/// dimension j a separate "trunks.j" = mlp(obs_dim + j, hidden, bins, depth) gives the logits of
/// p(a_j | s, v_0 … v_{j−1}); the previous dimensions enter as continuous scalars after the state.
/// Sampling draws dimension by dimension and feeds the sampled bucket centre forward; log_prob and
/// training use teacher forcing with the dataset action (its bucket centre, or the raw value with
/// ArCondition::raw). Deterministic acting takes each dimension's most likely bucket.
class AutoregressivePolicy final : public Policy {
 public:
  /// Adds the act_dim trunks (zeros); the spec must carry the bounds (fit_bounds).
  explicit AutoregressivePolicy(const PolicySpec& spec);
  void init(core::Rng& rng) override;
  void act(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
           std::span<core::Rng> rngs) override;
  void log_prob(std::span<const float> obs, std::span<const float> actions, int n, std::span<float> out) override;
  double loss_backward(std::span<const float> obs, std::span<const float> actions, int n,
                       std::span<const float> weights) override;

  /// Bucket of value `a` in dim j: clip(floor((a − low)/(w + 1e-8)), 0, bins − 1).
  [[nodiscard]] int discretize(float a, int j) const;
  /// Centre of bucket k in dim j: k·w + low + 0.5·w.
  [[nodiscard]] float undiscretize(int k, int j) const;
  /// Per-dimension logits for teacher-forced inputs (for tests): logits (n x bins) of dimension j.
  void logits(std::span<const float> obs, std::span<const float> actions, int n, int j, std::span<float> out);

 private:
  nn::MlpWorkspace& workspace(int j, int n);
  // Writes x_j (n x (obs_dim + j)) = [s, cond_0 … cond_{j−1}] from normalised obs and conditioning values.
  std::span<const float> build_input(std::span<const float> obs, std::span<const float> cond, int n, int j);
  // Teacher-forcing values (n x act_dim) for dataset actions.
  std::span<const float> teacher_values(std::span<const float> actions, int n);
  std::vector<nn::Mlp> trunks_;
  std::vector<std::unique_ptr<nn::MlpWorkspace>> ws_;
  std::vector<float> width_;    // (act_dim) bucket widths (high − low)/bins, float32 like the reference
  std::vector<float> x_;        // (n x (obs_dim + j))
  std::vector<float> cond_;     // (n x act_dim) conditioning values
  std::vector<float> logits_;   // (n x bins)
  std::vector<float> dlogits_;  // (n x bins)
  std::vector<int> labels_;     // (n)
  std::vector<float> values_;   // (n x act_dim) sampled values
};

}  // namespace mimic::policies
