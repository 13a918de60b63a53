// `mimic main`: the course handouts' launcher, as written in them:
//   mimic main --env reacher|pointmaze --train behavior_cloning|dagger --policy gaussian|autoregressive
//   mimic main --task behavior_cloning|dagger|policy_gradient
#include <cstdint>
#include <cstdio>

#include "parse_args.h"
#include "train_run.h"

import mimic.learners.cli;
import mimic.learners.diffusion;  // --algo diffusion / --train diffusion (diffusion engineer)

namespace {
namespace cli = mimic::learners::cli;

int run(int argc, char** argv) {
  CLI::App app{"The course handouts' commands: CSE 579 (--env/--train/--policy) and CSE 571 (--task).", "mimic main"};
  mimic_cli::TrainFlags f;
  mimic::learners::diffusion::CliArgs d;  // diffusion-only flags
  app.add_option("--env", f.env, "reacher (reacher-v4) | pointmaze (pointmaze-course)");
  app.add_option("--train", f.train, "behavior_cloning | dagger (default behavior_cloning)");
  app.add_option("--policy", f.policy, "gaussian | autoregressive (default gaussian)");
  app.add_option("--task", f.task, "behavior_cloning | dagger | policy_gradient (CSE 571)");
  mimic_cli::add_common_train_flags(app, f);
  app.add_option("--recipe", d.recipe, "diffusion: course | maniskill");
  app.add_option("--sampler", d.sampler, "diffusion: evaluation sampler ddpm | ddim");
  app.add_option("--sampling-steps", d.sampling_steps, "diffusion: DDIM steps");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  f.command.assign(argv + 1, argv + argc);
  f.command.insert(f.command.begin(), "main");
  if (f.train == "diffusion") {
    if (f.help_config) return std::printf("config keys of algo diffusion:\n%s", mimic::learners::diffusion::diffusion_config_keys().c_str()), 0;
    d.env = f.env;
    d.expert_episodes = f.expert_episodes;
    d.seed = static_cast<std::uint64_t>(f.seed);
    d.out = f.out;
    d.sets = f.sets;
    d.resume = f.resume;  // --resume / --resume-every for diffusion runs
    d.resume_every = f.resume_every;
    d.command = mimic_cli::resumable_command(f.command);
    d.alias = true;
    return mimic::learners::diffusion::run_cli(d);
  }
  return mimic_cli::run_main_command(f);
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"main", "the course handouts' commands (reacher/pointmaze BC and DAgger, 571 tasks)", &run});

}  // namespace
