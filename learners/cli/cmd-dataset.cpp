// `mimic dataset info F`: episodes, steps, returns, success rate and labelled splits (two-route).
#include "parse_args.h"

#include <cstdio>
#include <string>
import mimic.core;
import mimic.data;
import mimic.learners.cli;

namespace {
namespace cli = mimic::learners::cli;
namespace data = mimic::data;

int run(int argc, char** argv) {
  CLI::App app{
      "Inspect demonstration datasets (mimic/Minari HDF5 or Minari directories, Minari 0.4, D4RL maze2d "
      "HDF5, NumPy .npz).",
      "mimic dataset"};
  app.require_subcommand(1);
  std::string path;
  CLI::App* info =
      app.add_subcommand("info", "print episodes, steps, episode lengths, returns, success rate and the route split");
  info->add_option("FILE", path, "the dataset file or Minari directory")->required();
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;

  auto ds = data::read_dataset(path);
  if (!ds) return cli::report(ds.error());
  const data::DatasetStats stats = data::compute_stats(*ds);
  std::printf("file: %s\n", path.c_str());
  if (!ds->meta.env_name.empty()) std::printf("env: %s\n", ds->meta.env_name.c_str());
  if (!ds->meta.algorithm.empty()) std::printf("algorithm: %s\n", ds->meta.algorithm.c_str());
  std::printf("obs_dim: %lld\nact_dim: %lld\n", static_cast<long long>(ds->meta.obs_dim),
              static_cast<long long>(ds->meta.act_dim));
  std::string text = data::format_stats(stats);
  if (!text.empty() && text.back() != '\n') text += '\n';
  std::fputs(text.c_str(), stdout);
  std::fflush(stdout);
  return 0;
}

[[maybe_unused]] const bool kAdded = cli::add_command({"dataset", "inspect a dataset: `mimic dataset info F`", &run});

}  // namespace
