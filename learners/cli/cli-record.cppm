module;
#include <cstdint>
#include <string>
#include <vector>
export module mimic.learners.cli:record;
import mimic.core;
import mimic.data;
import mimic.envs.api;
import mimic.envs.registry;

export namespace mimic::learners::cli {

/// A collection run: what acts, how many episodes, which seed.
struct CollectOptions {
  int episodes = 1;        // episodes to record
  std::uint64_t seed = 0;  // episode 0 starts with reset(seed); later episodes continue its stream
  std::string algorithm;   // Minari algorithm_name, e.g. "expert:analytic" or "uniform-random"
};

/// Records `options.episodes` episodes of `env` (one env, no auto-reset) acting with `expert`, or
/// with uniform random actions when it is null. Actions are rounded to float32 before they are
/// applied, so the float32 actions Minari stores are exactly the ones simulated. Each episode
/// holds observations (n + 1 rows), actions, rewards, terminations, truncations, infos/success
/// (n + 1), and infos/qpos, infos/qvel (and infos/goal for goal envs), the state before and
/// after every step, which is what replay restores and compares. Dict-observation envs get
/// meta.obs_keys (EnvInfo::obs_layout); envs with routes label each episode ("route").
data::Dataset collect_dataset(const envs::Env& env, envs::Expert* expert, const envs::registry::EnvInfo& info,
                              const CollectOptions& options);

/// What re-simulating one recorded episode found.
struct ReplayReport {
  std::int64_t steps = 0;
  double max_state_deviation = 0.0;        // max |qpos - recorded|, |qvel - recorded| over every step
  double max_obs_deviation = 0.0;          // max |obs - recorded observation| (flat observation layouts)
  double max_reward_deviation = 0.0;       // max |reward - recorded reward|
  std::int64_t first_deviating_step = -1;  // first step whose state differs at all, -1 when none
};

/// How to read a dataset back for `info`'s env: its dict-observation keys in the env's flat order.
data::ReadOptions read_options_for(const envs::registry::EnvInfo& info);

/// Restores the episode's recorded initial state (infos qpos/qvel/goal row 0) with set_state,
/// applies its recorded actions and compares every later state. Errors (bad input): the episode
/// lacks the state infos, or its sizes do not fit the env.
core::Expected<ReplayReport> replay_episode(const envs::Env& env, const envs::registry::EnvInfo& info,
                                            const data::Dataset& dataset, std::size_t episode);

}  // namespace mimic::learners::cli
