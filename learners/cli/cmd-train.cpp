// `mimic train --env E --algo bc|dagger|reinforce --policy mlp|gaussian|autoregressive [...]`.
#include <cstdint>
#include <cstdio>

#include "parse_args.h"
#include "train_run.h"

import mimic.learners.cli;
import mimic.learners.diffusion;  // --algo diffusion / --train diffusion (diffusion engineer)

namespace {
namespace cli = mimic::learners::cli;

int run(int argc, char** argv) {
  CLI::App app{"Train a policy (behaviour cloning, DAgger or REINFORCE); writes runs/NAME/.", "mimic train"};
  mimic_cli::TrainFlags f;
  mimic::learners::diffusion::CliArgs d;  // diffusion-only flags
  app.add_option("--env", f.env, "environment name (`mimic envs` lists them)");
  app.add_option("--algo", f.algo, "bc | dagger | reinforce (required unless --resume)");
  app.add_option("--policy", f.policy, "mlp | gaussian | autoregressive");
  mimic_cli::add_common_train_flags(app, f);
  app.add_option("--recipe", d.recipe, "diffusion: course | maniskill");
  app.add_option("--sampler", d.sampler, "diffusion: evaluation sampler ddpm | ddim");
  app.add_option("--sampling-steps", d.sampling_steps, "diffusion: DDIM steps");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  f.command.assign(argv + 1, argv + argc);
  f.command.insert(f.command.begin(), "train");
  if (f.algo.empty() && f.resume.empty()) {
    std::fprintf(stderr, "mimic train: --algo is required (see 'mimic train --help')\n");
    return 2;
  }
  if (f.algo == "diffusion") {
    if (f.help_config) return std::printf("config keys of algo diffusion:\n%s", mimic::learners::diffusion::diffusion_config_keys().c_str()), 0;
    d.env = f.env;
    d.expert_episodes = f.expert_episodes;
    d.seed = static_cast<std::uint64_t>(f.seed);
    d.out = f.out;
    d.sets = f.sets;
    d.resume = f.resume;  // --resume / --resume-every for diffusion runs
    d.resume_every = f.resume_every;
    d.command = mimic_cli::resumable_command(f.command);
    d.alias = false;
    return mimic::learners::diffusion::run_cli(d);
  }
  return mimic_cli::run_train_command(f);
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"train", "train a policy: bc | dagger | reinforce on any env", &run});

}  // namespace
