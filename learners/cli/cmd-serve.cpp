// `mimic serve --env E`: the JSON-lines step protocol on stdin/stdout (README "mimic serve").
#include "parse_args.h"

#include <cstdint>
#include <iostream>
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
  CLI::App app{"Serve one env over JSON lines: one request per line on stdin, one reply per line on stdout "
               "(commands spec, reset, step, get_state, set_state, expert, close; see README).",
               "mimic serve"};
  std::string env_name, expert_mode;
  double noise = 0.0;
  std::uint64_t seed = 0;
  reg::EnvOptions env_options;
  app.add_option("--env", env_name, "environment name (" + cli::join(reg::env_names()) + ")")->required();
  app.add_option("--expert-mode", expert_mode, "mode of the expert answering {\"cmd\":\"expert\"} (default: the env's first)");
  app.add_option("--noise", noise, "std of Gaussian noise added to every expert action, then clipped (default 0)");
  app.add_option("--seed", seed, "seed of the expert's randomness until the first seeded reset (default 0)");
  app.add_option("--max-steps", env_options.max_steps, "override the episode cap (0 = the env's own)");
  app.add_option("--env-param", env_options.params, "env-specific option KEY=VALUE (repeatable)");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;

  auto env = reg::make_env(env_name, env_options);
  if (!env) return cli::report(env.error());
  cli::ServeTarget target;
  target.env = std::move(*env);
  target.expert_seed = seed;
  auto info = reg::env_info(env_name);
  if (!info) return cli::report(info.error());
  target.goal_offset = info->goal_offset;
  auto expert = reg::make_expert(env_name, {expert_mode, noise}, env_options);
  if (expert) {
    target.expert = std::move(*expert);
  } else if (!expert_mode.empty() || noise != 0.0) {
    return cli::report(expert.error());  // asked for an expert explicitly: a bad mode is bad input
  } else {
    target.no_expert_reason = expert.error().describe();
  }
  std::ios::sync_with_stdio(false);
  cli::ServeSession session(std::move(target));
  return cli::serve_lines(session, std::cin, std::cout);
}

[[maybe_unused]] const bool kAdded = cli::add_command({"serve", "drive one env over JSON lines on stdin/stdout", &run});

}  // namespace
