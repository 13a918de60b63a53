// `mimic serve --env E`: the JSON-lines step protocol on stdin/stdout (README "mimic serve").
#include "parse_args.h"

#include <cstdint>
#include <iostream>
#include <string>
#include <utility>
import mimic.core;
import mimic.envs.registry;
import mimic.learners.cli;

namespace {
namespace cli = mimic::learners::cli;

int run(int argc, char** argv) {
  CLI::App app{"Serve one env over JSON lines: one request per line on stdin, exactly one reply per line on "
               "stdout (commands spec, reset, step, get_state, set_state, expert, close; README \"mimic serve\").",
               "mimic serve"};
  cli::EnvFlags flags;
  std::uint64_t seed = 0;
  mimic_cli::add_env_flags(app, flags, mimic_cli::ExpertFlags::options);
  app.add_option("--seed", seed, "seed of the expert's randomness until the first seeded reset (default 0)");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;

  auto setup = cli::build_env(flags, false);
  if (!setup) return cli::report(setup.error());
  cli::ServeTarget target;
  target.env = std::move(setup->env);
  target.expert = std::move(setup->expert);
  target.no_expert_reason = setup->no_expert_reason;
  target.goal_offset = setup->info.goal_offset;
  target.expert_seed = seed;
  std::ios::sync_with_stdio(false);
  cli::ServeSession session(std::move(target));
  return cli::serve_lines(session, std::cin, std::cout);
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"serve", "drive one env over JSON lines on stdin/stdout (the language-neutral step protocol)", &run});

}  // namespace
