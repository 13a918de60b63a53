module;
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
export module mimic.policies:spec;
import mimic.core;
import mimic.dist;

export namespace mimic::policies {

/// The policy classes: deterministic MLP trained by MSE (571 BCPolicy), diagonal Gaussian MLP with a
/// state-dependent log-std (579 PolicyGaussian, 571 RLPolicy), autoregressive discretised (579, docs/algorithms.md §5),
/// and the diffusion policy behind the Policy interface (DiffusionActor; built from a DiffusionSpec,
/// never by make_policy, and trained by mimic.learners.diffusion, not by loss_backward).
enum class PolicyKind { mlp, gaussian, autoregressive, diffusion };

/// "mlp", "gaussian", "autoregressive".
std::string_view kind_name(PolicyKind kind);
/// Parses a kind name; the error lists the valid ones.
core::Expected<PolicyKind> parse_kind(std::string_view name);

/// What the autoregressive policy feeds forward as the previous dimensions' values in training
/// (teacher forcing). Sampling always feeds the sampled bucket's centre, so `centres` (the default)
/// trains on exactly what the policy sees at test time; `raw` feeds the dataset's continuous action.
enum class ArCondition { centres, raw };

/// The deterministic MLP's loss reduction: F.mse_loss (mean over B × A) or Σ_dims mean_batch.
enum class MseReduction { mean_all, sum_dims_mean_batch };

/// Per-feature affine standardisation x' = (x − mean)/std; empty vectors mean "off".
struct Normalizer {
  std::vector<float> mean;  // (dim) or empty
  std::vector<float> std;   // (dim) or empty; already guarded (population std + 1e-8)

  /// True when statistics are present.
  [[nodiscard]] bool active() const { return !mean.empty(); }
};

/// Fits a Normalizer to `rows` (n x dim, row-major): per-dimension mean and population std + 1e-8.
Normalizer fit_normalizer(std::span<const float> rows, int dim);

/// Everything that defines a policy's architecture and its fixed (non-trained) numbers; saved in
/// every checkpoint, so a checkpoint rebuilds its policy without any other input.
struct PolicySpec {
  PolicyKind kind = PolicyKind::gaussian;
  int obs_dim = 0;
  int act_dim = 0;
  int hidden_dim = 128;
  int hidden_depth = 2;
  dist::GaussianConfig gaussian;                        // gaussian only
  int bins = 10;                                        // autoregressive only
  std::vector<float> low;                               // (act_dim) autoregressive bucket range lower bounds
  std::vector<float> high;                              // (act_dim) upper bounds
  ArCondition condition = ArCondition::centres;         // autoregressive only
  MseReduction mse_reduction = MseReduction::mean_all;  // mlp only
  Normalizer obs_norm;                                  // optional observation standardisation
  Normalizer act_norm;                                  // optional action standardisation (mlp, gaussian)
};

/// Checks sizes and ranges; the error names the field.
core::Expected<void> validate(const PolicySpec& spec);

/// One line such as "gaussian mlp(11, 128, 4, 2)" or "autoregressive 2 x mlp(4+j, 128, 10, 2)".
std::string describe(const PolicySpec& spec);

/// The spec as JSON (the checkpoint's architecture section; normalisation statistics travel as tensors).
std::string spec_to_json(const PolicySpec& spec);
/// Parses spec_to_json output (without normaliser statistics); errors name the bad field.
core::Expected<PolicySpec> spec_from_json(std::string_view json);

/// Autoregressive bounds from expert actions (n x act_dim): per dim [min − margin, max + margin].
void fit_bounds(PolicySpec& spec, std::span<const float> actions, float margin);

}  // namespace mimic::policies

namespace mimic::policies {
// Module-internal: whether the architecture JSON says observations / actions are normalised
// (their statistics travel as checkpoint tensors).
std::pair<bool, bool> normalization_flags(std::string_view json);
}  // namespace mimic::policies
