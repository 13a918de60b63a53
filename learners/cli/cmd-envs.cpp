// `mimic envs`: the env names this build provides, with their sizes and expert modes.
#include "parse_args.h"

#include <cstdio>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.learners.cli;

namespace {
namespace cli = mimic::learners::cli;
namespace reg = mimic::envs::registry;

int run(int argc, char** argv) {
  CLI::App app{
      "List the environments this build provides: sizes, episode cap, frame rate, expert modes and the --env-param "
      "options each accepts.",
      "mimic envs"};
  bool names_only = false;
  app.add_flag("--names", names_only, "print only the names, one per line");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  for (const std::string& name : reg::env_names()) {
    if (names_only) {
      std::printf("%s\n", name.c_str());
      continue;
    }
    auto env = reg::make_env(name);
    auto info = reg::env_info(name);
    if (!env) return cli::report(env.error());
    if (!info) return cli::report(info.error());
    const mimic::envs::EnvSpec& s = (*env)->spec();
    std::printf("%s: obs_dim %d, act_dim %d, max_steps %d, %d fps\n  %s\n  expert modes: %s\n  env params: %s\n",
                name.c_str(), s.obs_dim, s.act_dim, s.max_steps, s.render_fps, info->summary.c_str(),
                info->expert_modes.empty() ? "(none)" : cli::join(info->expert_modes).c_str(),
                info->params.empty() ? "(none)" : cli::join(info->params).c_str());
  }
  return 0;
}

[[maybe_unused]] const bool kAdded = cli::add_command({"envs", "list the environments of this build", &run});

}  // namespace
