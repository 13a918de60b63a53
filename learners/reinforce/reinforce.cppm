module;
#include <cstdint>
#include <cstdio>
#include <functional>
#include <span>
#include <string_view>
#include <vector>
export module mimic.learners.reinforce;
import mimic.core;
import mimic.envs.api;
import mimic.policies;
import mimic.learners.common;

export namespace mimic::learners::reinforce {

/// How the batch's returns-to-go are scaled before the baseline fit and the policy step.
enum class ReturnNormalization {
  batch,     ///< (G − mean)/(population std + 1e-9) over the whole batch (docs/algorithms.md §7 step 2)
  skeleton,  ///< G − mean/(std + 1e-9): the 571 skeleton's hint taken literally, which the handout's printed run
             ///< follows
  none,      ///< raw returns-to-go
};

/// Parses "batch" | "skeleton" | "none".
core::Expected<ReturnNormalization> parse_return_normalization(std::string_view name);

/// REINFORCE with a learned state-value baseline (docs/algorithms.md §7, 571 policy_gradient.py).
struct ReinforceOptions {
  int num_iters = 100;
  int num_trajs = 100;       // trajectories per iteration
  int episode_length = 200;  // step cap of each trajectory
  double gamma = 0.99;
  ReturnNormalization return_normalization = ReturnNormalization::batch;
  double lr = 1e-3;           // policy Adam
  double baseline_lr = 1e-3;  // baseline Adam
  int baseline_epochs = 5;
  int baseline_batch_size = 64;  // N // 64 minibatches per epoch, remainder dropped
  int log_every = 10;            // `Episode: …` line every N iterations (0 = none)
  std::uint64_t seed = 0;        // iteration i's rollouts use streams derived from (seed, i)
  int start_iter = 0;            // --resume: iterations already done
};

/// Returns-to-go of one trajectory: G_{T−1} = r_{T−1}, G_t = r_t + γ·G_{t+1}.
std::vector<double> returns_to_go(std::span<const double> rewards, double gamma);

/// Scales `values` in place as `mode` says, with the population std (NumPy's default ddof 0).
void normalize(std::span<double> values, ReturnNormalization mode = ReturnNormalization::batch);

/// Called after each iteration with the iteration, the batch's mean return, its longest path and
/// the policy loss; an error stops training.
using IterHook = std::function<core::Expected<void>(int iter, double mean_return, int max_length, double loss)>;

/// Per-iteration mean returns and longest paths.
struct ReinforceResult {
  std::vector<double> mean_returns;  // (iterations)
  std::vector<int> max_lengths;      // (iterations)
};

/// Trains the Gaussian `policy` (571 RLPolicy: no clamp, σ = exp(logσ)) with `baseline` (a
/// deterministic MLP with act_dim 1, trained by MSE). Per iteration: sample num_trajs trajectories,
/// log, compute normalised returns-to-go, fit the baseline (baseline_epochs × N // batch minibatches),
/// then ONE policy step on −mean(log π(a|s)·(G − b(s))) over all N states, b from the updated baseline.
/// With `policy_trainer` / `baseline_trainer` (Adam(lr) / Adam(baseline_lr) on the two nets, possibly
/// restored by --resume) they are used instead of fresh ones.
core::Expected<ReinforceResult> train_reinforce(policies::Policy& policy, policies::Policy& baseline,
                                                const envs::Env& env, const ReinforceOptions& options,
                                                core::Rng& data_rng, std::FILE* out, const IterHook& hook = {},
                                                Trainer* policy_trainer = nullptr, Trainer* baseline_trainer = nullptr);

}  // namespace mimic::learners::reinforce
