// `mimic replay --env E --dataset F [--episode k]`: re-simulate recorded actions from the
// recorded initial state and report how far the states drift from the recording.
#include "parse_args.h"

#include <algorithm>
#include <cstdio>
#include <string>
import mimic.core;
import mimic.data;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.learners.cli;

namespace {
namespace cli = mimic::learners::cli;
namespace data = mimic::data;
namespace core = mimic::core;

int run(int argc, char** argv) {
  CLI::App app{
      "Replay recorded actions from each episode's recorded initial state (infos qpos/qvel[/goal] row 0, "
      "via set_state) and report the max state deviation from the recorded states. For mimic's own data "
      "it is 0 (the same binary) and at most 1e-12 by contract.",
      "mimic replay"};
  cli::EnvFlags flags;
  std::string path;
  int episode = -1;
  double tolerance = -1.0;
  mimic_cli::add_env_flags(app, flags, mimic_cli::ExpertFlags::none);
  app.add_option("--dataset", path, "dataset recorded with `mimic collect` (mimic/Minari HDF5 or Minari directory)")
      ->required();
  app.add_option("--episode", episode, "replay only episode k (default: every episode)");
  app.add_option("--tolerance", tolerance,
                 "exit with status 1 when the max state deviation exceeds this (default: report only)");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;

  auto setup = cli::build_env(flags, false);
  if (!setup) return cli::report(setup.error());
  const mimic::envs::EnvSpec& spec = setup->env->spec();
  auto ds = data::read_dataset(path, cli::read_options_for(setup->info));
  if (!ds) return cli::report(ds.error());
  if (auto ok = data::check_dims(*ds, path, spec.obs_dim, spec.act_dim); !ok) return cli::report(ok.error());
  if (!ds->meta.env_name.empty() && ds->meta.env_name != spec.name) {
    return cli::report(
        core::make_error(core::ErrorCode::mismatch, "recorded on env " + ds->meta.env_name + ", not " + spec.name)
            .with_context("dataset " + path));
  }
  const std::size_t first = episode < 0 ? 0 : static_cast<std::size_t>(episode);
  const std::size_t last = episode < 0 ? ds->episodes.size() : first + 1;
  double worst = 0.0;
  std::int64_t steps = 0;
  for (std::size_t k = first; k < last; ++k) {
    auto r = cli::replay_episode(*setup->env, setup->info, *ds, k);
    if (!r) return cli::report(r.error().with_context("dataset " + path));
    std::printf(
        "episode %zu: %lld steps, max state deviation %.3g, max obs deviation %.3g, max reward deviation %.3g%s\n", k,
        static_cast<long long>(r->steps), r->max_state_deviation, r->max_obs_deviation, r->max_reward_deviation,
        r->first_deviating_step >= 0 ? (", first deviating step " + std::to_string(r->first_deviating_step)).c_str()
                                     : "");
    worst = std::max(worst, r->max_state_deviation);
    steps += r->steps;
  }
  std::printf("replayed %zu episode(s), %lld steps: max state deviation %.17g\n", last - first,
              static_cast<long long>(steps), worst);
  std::fflush(stdout);
  if (tolerance >= 0.0 && !(worst <= tolerance)) {
    std::fprintf(stderr, "replay: max state deviation %.3g exceeds the tolerance %.3g\n", worst, tolerance);
    return 1;
  }
  return 0;
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"replay", "re-simulate a dataset's actions and report the max state deviation", &run});

}  // namespace
