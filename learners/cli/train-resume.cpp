// `--resume` glue of mimic train / main that needs no training state: the recorded command and
// `--resume runs/NAME` given alone (the snapshot's command is re-dispatched with --resume added).
#include "train_run.h"

#include <filesystem>
#include <string>
#include <vector>
import mimic.core;
import mimic.learners.resume;
import mimic.learners.cli;

namespace mimic_cli {

std::vector<std::string> resumable_command(const std::vector<std::string>& command) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < command.size(); ++i) {
    if (command[i] == "--resume") {
      ++i;
      continue;
    }
    if (command[i].rfind("--resume=", 0) == 0) continue;
    out.push_back(command[i]);
  }
  return out;
}

int resume_alone(const TrainFlags& f) {
  namespace R = mimic::learners::resume;
  namespace cli = mimic::learners::cli;
  using mimic::core::ErrorCode;
  const std::string path = f.resume + "/" + R::kFileName;
  if (!std::filesystem::exists(path) && std::filesystem::exists(f.resume + "/eval.json")) {
    return cli::report(mimic::core::make_error(
        ErrorCode::invalid_argument, "--resume " + f.resume + ": the run has finished (no " + R::kFileName + ")"));
  }
  auto s = R::load(path);
  if (!s) return cli::report(s.error().with_context("--resume " + f.resume));
  std::vector<std::string> args = {"mimic"};
  args.insert(args.end(), s->progress.command.begin(), s->progress.command.end());
  args.insert(args.end(), {"--resume", f.resume});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return cli::dispatch(static_cast<int>(argv.size()), argv.data());
}

}  // namespace mimic_cli
