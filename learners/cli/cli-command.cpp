module;
#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>
module mimic.learners.cli;
import mimic.core;

namespace mimic::learners::cli {
namespace {

// Function-local so registration from other translation units' static initialisers is safe
// regardless of initialisation order.
std::vector<Command>& table() {
  static std::vector<Command> entries;
  return entries;
}

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "mimic: imitation and reinforcement learning on Reacher, InvertedPendulum and PointMaze\n\n"
               "usage: mimic <command> [options]\n"
               "       mimic <command> --help    (every flag of that command)\n\ncommands:\n");
  for (const Command& c : commands()) std::fprintf(out, "  %-10s %s\n", c.name.c_str(), c.summary.c_str());
}

}  // namespace

bool add_command(Command command) {
  core::check(command.run != nullptr && !command.name.empty(),
              "add_command: a command needs a name and a run function");
  for (const Command& c : table()) core::check(c.name != command.name, "add_command: duplicate command name");
  table().push_back(std::move(command));
  return true;
}

std::vector<Command> commands() {
  std::vector<Command> sorted = table();
  std::sort(sorted.begin(), sorted.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  return sorted;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (k > 0) out += ", ";
    out += items[k];
  }
  return out;
}

int report(const core::Error& error) {
  std::string line = error.describe();
  // One line, always: a multi-line cause (e.g. from a library) is folded.
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  return kExitBadInput;
}

int dispatch(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return kExitBadInput;
  }
  const std::string_view word = argv[1];
  if (word == "--help" || word == "-h" || word == "help") {
    if (word == "help" && argc >= 3) {
      // `mimic help serve` is `mimic serve --help`.
      for (const Command& c : table()) {
        if (c.name == argv[2]) {
          std::string prog = "mimic " + c.name;
          char help_flag[] = "--help";
          char* args[] = {prog.data(), help_flag, nullptr};
          return c.run(2, args);
        }
      }
    } else {
      print_usage(stdout);
      return 0;
    }
  }
  const std::string_view wanted = (word == "help") ? std::string_view(argv[2]) : word;
  for (const Command& c : table()) {
    if (c.name == wanted) {
      std::string prog = "mimic " + c.name;
      std::vector<char*> args;
      args.push_back(prog.data());
      for (int k = 2; k < argc; ++k) args.push_back(argv[k]);
      args.push_back(nullptr);
      return c.run(static_cast<int>(args.size()) - 1, args.data());
    }
  }
  std::vector<std::string> names;
  for (const Command& c : commands()) names.push_back(c.name);
  return report(core::make_error(core::ErrorCode::invalid_argument,
                                 "unknown command '" + std::string(wanted) + "'; valid: " + join(names)));
}

}  // namespace mimic::learners::cli
