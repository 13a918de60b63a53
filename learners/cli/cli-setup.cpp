module;
#include <memory>
#include <string>
#include <utility>
module mimic.learners.cli;
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;

namespace mimic::learners::cli {

core::Expected<EnvSetup> build_env(const EnvFlags& flags, bool need_expert) {
  namespace reg = envs::registry;
  const reg::EnvOptions options{flags.max_steps, flags.env_params};
  auto env = reg::make_env(flags.env, options);
  if (!env) return env.error();
  auto info = reg::env_info(flags.env);
  if (!info) return info.error();
  EnvSetup setup;
  setup.env = std::move(*env);
  setup.info = std::move(*info);
  auto expert = reg::make_expert(flags.env, {flags.expert_mode, flags.noise}, options);
  if (expert) {
    setup.expert = std::move(*expert);
  } else if (need_expert || !flags.expert_mode.empty() || flags.noise != 0.0) {
    return expert.error();
  } else {
    setup.no_expert_reason = expert.error().describe();
  }
  return setup;
}

}  // namespace mimic::learners::cli
