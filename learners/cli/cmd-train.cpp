// The two training commands, on one option definition:
//   mimic train --env E --algo bc|dagger|reinforce --policy mlp|gaussian|autoregressive [...]
//   mimic main  --env reacher|pointmaze --train behavior_cloning|dagger --policy gaussian|autoregressive [...]
//   mimic main  --task behavior_cloning|dagger|policy_gradient [...]
// `mimic main` (the course handouts' launcher) accepts every `mimic train` option.
#include <cstdint>
#include <cstdio>
#include <string>

#include "parse_args.h"
#include "train_run.h"

import mimic.core;
import mimic.envs.registry;
import mimic.learners.common;
import mimic.learners.cli;
import mimic.learners.diffusion; // --algo diffusion / --train diffusion (diffusion engineer)

namespace {
namespace cli = mimic::learners::cli;
namespace diffusion = mimic::learners::diffusion;

enum class Command { train, main };

// --video of a diffusion run: the learner sits below the CLI, so the command hands it the CLI's
// env check and recorder. The films replay the final evaluation from final.ckpt on its streams.
mimic::core::Expected<void> film_diffusion_run(const diffusion::FinalEvaluation& e) {
  auto env = mimic::envs::registry::make_env(e.env);
  if (!env) return env.error();
  auto info = mimic::envs::registry::env_info(e.env);
  if (!info) return info.error();
  auto loaded = diffusion::load_policy_checkpoint(e.checkpoint, {});
  if (!loaded) return loaded.error();
  mimic::learners::EvalProtocol protocol;
  protocol.episodes = e.episodes;
  protocol.episode_length = (*env)->spec().max_steps;
  protocol.env_seed = e.streams.env_seed;
  protocol.policy_seed = e.streams.policy_seed;
  return cli::film_evaluation(**env, *info, *loaded->policy, protocol, e.record, e.dir);
}

int run(Command which, int argc, char** argv) {
  const bool alias = which == Command::main;
  CLI::App app{alias ? "The course handouts' commands: CSE 579 (--env/--train/--policy) and CSE 571 (--task)."
                     : "Train a policy (behaviour cloning, DAgger or REINFORCE); writes runs/NAME/.",
               alias ? "mimic main" : "mimic train"};
  mimic_cli::TrainFlags f;
  diffusion::CliArgs d;  // diffusion-only flags
  if (alias) {
    app.add_option("--env", f.env, "reacher (reacher-v4) | pointmaze (pointmaze-course)");
    app.add_option("--train", f.train, "behavior_cloning | dagger (default behavior_cloning)");
    app.add_option("--policy", f.policy, "gaussian | autoregressive (default gaussian)");
    app.add_option("--task", f.task, "behavior_cloning | dagger | policy_gradient (CSE 571)");
  } else {
    app.add_option("--env", f.env, "environment name (`mimic envs` lists them)");
    app.add_option("--algo", f.algo, "bc | dagger | reinforce (required unless --resume)");
    app.add_option("--policy", f.policy, "mlp | gaussian | autoregressive");
  }
  mimic_cli::add_common_train_flags(app, f);
  app.add_option("--recipe", d.recipe, "diffusion: course | maniskill");
  app.add_option("--sampler", d.sampler, "diffusion: evaluation sampler ddpm | ddim");
  app.add_option("--sampling-steps", d.sampling_steps, "diffusion: DDIM steps");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  f.command.assign(argv + 1, argv + argc);
  f.command.insert(f.command.begin(), alias ? "main" : "train");
  if (!alias && f.algo.empty() && f.resume.empty()) {
    std::fprintf(stderr, "mimic train: --algo is required (see 'mimic train --help')\n");
    return 2;
  }
  if ((alias ? f.train : f.algo) == "diffusion") {
    if (f.help_config)
      return std::printf("config keys of algo diffusion:\n%s", diffusion::diffusion_config_keys().c_str()), 0;
    d.env = f.env;
    d.expert_episodes = f.expert_episodes;
    d.seed = static_cast<std::uint64_t>(f.seed);
    d.out = f.out;
    d.sets = f.sets;
    d.resume = f.resume;  // --resume / --resume-every for diffusion runs (diffusion-integration)
    d.resume_every = f.resume_every;
    d.video = f.video;  // --video N films the final evaluation's first episodes (diffusion-cli.cpp)
    d.command = mimic_cli::resumable_command(f.command);
    d.alias = alias;
    return diffusion::run_cli(d, {.check = cli::check_video_env, .film = film_diffusion_run});
  }
  return alias ? mimic_cli::run_main_command(f) : mimic_cli::run_train_command(f);
}

[[maybe_unused]] const bool kAddedTrain =
    cli::add_command({"train", "train a policy: bc | dagger | reinforce on any env",
                      [](int argc, char** argv) { return run(Command::train, argc, argv); }});
[[maybe_unused]] const bool kAddedMain =
    cli::add_command({"main", "the course handouts' commands (reacher/pointmaze BC and DAgger, 571 tasks)",
                      [](int argc, char** argv) { return run(Command::main, argc, argv); }});

}  // namespace
