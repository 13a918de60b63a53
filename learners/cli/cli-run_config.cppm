module;
#include <cstdint>
#include <string>
#include <vector>
export module mimic.learners.cli:run_config;
import mimic.core;
import mimic.envs.api;
import mimic.policies;
import mimic.learners.common;

export namespace mimic::learners::cli {

/// The config flags of a training command, in the order they apply.
struct RunConfigFlags {
  std::vector<std::string> files;  // --config F (JSON objects), merged in order
  std::vector<std::string> sets;   // --set key=value, applied after the files
  std::int64_t seed = 0;           // --seed S
  int expert_episodes = -1;        // --expert-episodes N (-1 = the config's)
};

/// A run's config: the algorithm's keys with the plan's defaults, then the config files, the --set
/// overrides, the seed and --expert-episodes (an error for an algorithm without that key), validated.
core::Expected<Config> build_run_config(const RunPlan& plan, const RunConfigFlags& flags);

/// The policy architecture a config asks for on `env`; with demonstrations, the observation (and
/// action) normalisers and the autoregressive bin bounds are fitted to them.
policies::PolicySpec policy_spec_from_config(const Config& config, policies::PolicyKind kind, const envs::EnvSpec& env,
                                             const Transitions* demos);

}  // namespace mimic::learners::cli
