// `mimic collect --env E --expert [--expert-mode M] [--noise s] --episodes N --seed S --out F.h5 [--minari-dir D]`.
#include "parse_args.h"

#include <cstdint>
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

int run(int argc, char** argv) {
  CLI::App app{
      "Record demonstrations as a Minari (>= 0.5 main-data layout) HDF5 file: root groups episode_0 ... "
      "with observations (N+1 rows), actions, rewards, terminations, truncations and infos "
      "(success, qpos, qvel, goal), metadata as root attributes.",
      "mimic collect"};
  cli::EnvFlags flags;
  int episodes = 0;
  std::uint64_t seed = 0;
  std::string out, minari_dir;
  mimic_cli::add_env_flags(app, flags, mimic_cli::ExpertFlags::flag_and_options);
  app.add_option("--episodes", episodes, "number of episodes to record")->required()->check(CLI::PositiveNumber);
  app.add_option("--seed", seed,
                 "seed of the first reset (later episodes continue its stream), the expert and its noise (default 0)");
  app.add_option("--out", out, "output HDF5 file (written atomically)")->required();
  app.add_option("--minari-dir", minari_dir,
                 "also write D/data/main_data.hdf5 and D/data/metadata.json, which Minari's own loader opens");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;

  auto setup = cli::build_env(flags, flags.expert);
  if (!setup) return cli::report(setup.error());
  cli::CollectOptions options;
  options.episodes = episodes;
  options.seed = seed;
  if (flags.expert) {
    const std::string mode = flags.expert_mode.empty() ? setup->info.expert_modes.front() : flags.expert_mode;
    options.algorithm = "expert:" + mode;
  } else {
    options.algorithm = "uniform-random";
  }
  data::Dataset ds =
      cli::collect_dataset(*setup->env, flags.expert ? setup->expert.get() : nullptr, setup->info, options);
  ds.meta.extra["expert_noise_sigma"] = cli::json_number(flags.noise);
  // Both outputs are staged and only then committed, so an error leaves neither half-written.
  auto file = cli::AtomicOutput::create(out, false);
  if (!file) return cli::report(file.error());
  if (auto ok = data::write_minari_hdf5(file->temp_path(), ds); !ok) return cli::report(ok.error());
  if (!minari_dir.empty()) {
    auto dir = cli::AtomicOutput::create(minari_dir, true);
    if (!dir) return cli::report(dir.error());
    if (auto ok = data::write_minari_dir(dir->temp_path(), ds); !ok) return cli::report(ok.error());
    if (auto ok = dir->commit(); !ok) return cli::report(ok.error());
  }
  if (auto ok = file->commit(); !ok) return cli::report(ok.error());
  const data::DatasetStats stats = data::compute_stats(ds);
  std::printf("wrote %s: %lld episodes, %lld steps, success rate %.3f%s%s\n", out.c_str(),
              static_cast<long long>(stats.episodes), static_cast<long long>(stats.steps), stats.success_rate,
              minari_dir.empty() ? "" : ", Minari dataset in ", minari_dir.c_str());
  return 0;
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"collect", "record expert (or random) demonstrations to a Minari HDF5 file", &run});

}  // namespace
