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

}  // namespace mimic_cli
