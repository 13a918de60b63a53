module;
#include <memory>
#include <string>
#include <vector>
export module mimic.learners.cli:setup;
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;

export namespace mimic::learners::cli {

/// The env and expert flags shared by serve, render, collect and replay (parse_args.h adds them).
struct EnvFlags {
  std::string env;                      // --env
  bool expert = false;                  // --expert: act with the env's scripted expert
  std::string expert_mode;              // --expert-mode ("" = the env's default)
  double noise = 0.0;                   // --noise: expert action noise sigma
  int max_steps = 0;                    // --max-steps (0 = the env's cap)
  std::vector<std::string> env_params;  // --env-param KEY=VALUE
};

/// An env built from EnvFlags, with its registry metadata and (when asked for) its expert.
struct EnvSetup {
  std::unique_ptr<envs::Env> env;
  std::unique_ptr<envs::Expert> expert;  // null unless requested and available
  envs::registry::EnvInfo info;
  std::string no_expert_reason;  // set when expert is null
};

/// Builds the env named by `flags`; with `need_expert` (or when an expert mode or noise is given)
/// also its expert, and a missing expert or bad mode is then an error. Errors are bad input.
core::Expected<EnvSetup> build_env(const EnvFlags& flags, bool need_expert);

}  // namespace mimic::learners::cli
