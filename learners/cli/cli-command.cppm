module;
#include <string>
#include <vector>
export module mimic.learners.cli:command;
import mimic.core;

export namespace mimic::learners::cli {

/// The exit status of every bad-input failure (unknown name, bad flag, missing or corrupt file).
inline constexpr int kExitBadInput = 2;

/// One `mimic <name>` subcommand. Each lives in its own cmd-<name>.cpp in the executable and
/// registers itself at static-initialisation time, so adding a subcommand is adding a file.
struct Command {
  std::string name;                             // the word after `mimic`, e.g. "serve"
  std::string summary;                          // one line for `mimic --help`
  int (*run)(int argc, char** argv) = nullptr;  // argv[0] is "mimic <name>"; returns the exit status
};

/// Adds `command` to the table; returns true so a file can write `const bool kAdded = add_command(...)`.
/// A duplicate name is a misuse and aborts.
bool add_command(Command command);

/// Every registered command, sorted by name.
std::vector<Command> commands();

/// Runs `mimic argv[1] ...`: dispatches to the named command, prints the command list for
/// `mimic`, `mimic --help` or `mimic help`, and reports an unknown command as bad input
/// (one line on stderr naming the valid commands, exit 2).
int dispatch(int argc, char** argv);

/// Prints `error` as one line on stderr and returns kExitBadInput. Every recoverable Error ends here.
int report(const core::Error& error);

/// Comma-separated list ("a, b, c"), for the "valid: ..." part of bad-input messages.
std::string join(const std::vector<std::string>& items);

}  // namespace mimic::learners::cli
