// CLI11 glue shared by the cmd-*.cpp files of the `mimic` executable (ordinary translation units,
// so CLI11 never crosses a module boundary). Kept tiny: parsing and the exit-code convention.
#pragma once
#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>

namespace mimic_cli {

// Parses argv into `app`. Returns nullopt to continue, or the exit status to return now:
// 0 after printing --help to stdout; 2 after one line on stderr for any parse error (unknown
// flag, missing required flag, a value that does not convert).
inline std::optional<int> parse_args(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::string line = app.get_name() + ": " + e.what();
    for (char& c : line) c = (c == '\n') ? ' ' : c;
    const CLI::App* failed = &app;
    for (const CLI::App* sub : app.get_subcommands()) failed = sub;
    std::fprintf(stderr, "%s (see '%s --help')\n", line.c_str(), failed->get_name().c_str());
    return 2;
  }
  return std::nullopt;
}

// Which expert flags a command takes.
enum class ExpertFlags {
  none,              // replay: the env only
  options,           // serve: --expert-mode, --noise (the expert answers {"cmd":"expert"})
  flag_and_options,  // render, collect: --expert to act with it, plus its options
};

// Adds the shared env flags to `app` (a template so this header needs no module types; Flags is
// mimic::learners::cli::EnvFlags).
template <class Flags>
void add_env_flags(CLI::App& app, Flags& flags, ExpertFlags expert, bool env_required = true) {
  CLI::Option* env = app.add_option("--env", flags.env, "environment name (`mimic envs` lists them)");
  if (env_required) env->required();
  if (expert == ExpertFlags::flag_and_options) {
    app.add_flag("--expert", flags.expert, "act with the env's scripted expert (default: uniform random actions)");
  }
  if (expert != ExpertFlags::none) {
    app.add_option("--expert-mode", flags.expert_mode,
                   "expert mode (default: the env's first; `mimic envs` lists them)");
    app.add_option("--noise", flags.noise,
                   "std of Gaussian noise added to every expert action component (default 0; README: noise)");
  }
  app.add_option("--max-steps", flags.max_steps, "override the env's episode cap (default 0 = the env's own)");
  app.add_option("--env-param", flags.env_params,
                 "env-specific option KEY=VALUE, repeatable (`mimic envs` lists them)");
}

}  // namespace mimic_cli
