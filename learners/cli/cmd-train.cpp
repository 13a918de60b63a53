// `mimic train --env E --algo bc|dagger|reinforce --policy mlp|gaussian|autoregressive [...]`.
#include "parse_args.h"
#include "train_run.h"

import mimic.learners.cli;

namespace {
namespace cli = mimic::learners::cli;

int run(int argc, char** argv) {
  CLI::App app{"Train a policy (behaviour cloning, DAgger or REINFORCE); writes runs/NAME/.", "mimic train"};
  mimic_cli::TrainFlags f;
  app.add_option("--env", f.env, "environment name (`mimic envs` lists them)");
  app.add_option("--algo", f.algo, "bc | dagger | reinforce")->required();
  app.add_option("--policy", f.policy, "mlp | gaussian | autoregressive");
  mimic_cli::add_common_train_flags(app, f);
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  return mimic_cli::run_train_command(f);
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"train", "train a policy: bc | dagger | reinforce on any env", &run});

}  // namespace
