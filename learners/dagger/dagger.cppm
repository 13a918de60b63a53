module;
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>
export module mimic.learners.dagger;
import mimic.core;
import mimic.envs.api;
import mimic.policies;
import mimic.learners.common;

export namespace mimic::learners::dagger {

/// How much of each DAgger round's rollouts the expert drives (docs/algorithms.md §4.3; default none = β ≡ 0).
enum class BetaSchedule { none, linear, exponential };

/// DAgger settings (docs/algorithms.md §4.1, §4.2; the config keys of the same names).
struct DaggerOptions {
  int num_dagger_iters = 10;
  int epochs_per_iter = 50;  // 579: int(num_epochs/10); 571: 400 (alias: 40)
  int num_trajs_per_dagger = 10;
  int batch_size = 32;
  int episode_length = 50;
  double lr = 1e-3;                    // one Adam for the whole run
  bool rollout_deterministic = false;  // 571 rolls out get_action (deterministic); 579 samples
  BetaSchedule beta_schedule = BetaSchedule::none;
  int beta_rounds = 15;           // R of LinearBetaSchedule
  double beta_p = 0.5;            // p of ExponentialBetaSchedule
  bool beta_per_episode = false;  // mixing granularity
  bool fresh_labels = true;       // relabel each state with a freshly started expert (see RolloutOptions)
  int log_every = 1;              // print `[%d, %5d] loss: %.8f` every N epochs (0 = none, 571)
  std::uint64_t seed = 0;         // rollouts of round r use streams derived from (seed, r)
  int start_round = 0;            // --resume: rounds already done (`data` then holds their aggregate)
};

/// β of round r under the schedule: linear min(1, max(0, (R − r)/R)), exponential p^r, none 0.
double beta_at(const DaggerOptions& options, int round);

/// Called after each round with the round index, optimiser steps so far, the last epoch's mean
/// loss and the round's average learner return; an error stops training.
using RoundHook = std::function<core::Expected<void>(int round, std::int64_t step, double loss, double avg_return)>;

/// What a run produced.
struct DaggerResult {
  std::vector<double> avg_returns;  // (rounds) the printed "Average DAgger return" values
  int final_size = 0;               // aggregated dataset size after the last round
  std::int64_t steps = 0;
};

/// The course loop: per round, E epochs of minibatch training on the aggregated data (one Adam for the
/// run), then num_trajs_per_dagger learner rollouts whose every visited state is labelled once by
/// `expert`, aggregated into `data`; prints the handout's lines to `out` (may be null).
/// With `trainer` (built on `policy` with Adam(lr), possibly restored by --resume) it is used instead of a fresh one.
core::Expected<DaggerResult> train_dagger(policies::Policy& policy, Transitions& data, const envs::Env& env,
                                          envs::Expert& expert, const DaggerOptions& options, core::Rng& data_rng,
                                          std::FILE* out, const RoundHook& hook = {}, Trainer* trainer = nullptr);

/// Parses "none" | "linear" | "exponential".
core::Expected<BetaSchedule> parse_beta_schedule(const std::string& name);

}  // namespace mimic::learners::dagger
