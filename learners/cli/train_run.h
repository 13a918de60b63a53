// Shared by the two commands of cmd-train.cpp (`mimic train`, `mimic main`; ordinary translation
// units of the `mimic` executable): the training flags and the entry points implemented in
// train-run.cpp. Module-free on purpose so it can be included before any import.
#pragma once
#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mimic_cli {

// Flags every training command accepts (`mimic train` and the handout aliases of `mimic main`).
struct TrainFlags {
  std::string env;                      // train: registry name; main: reacher | pointmaze
  std::string algo;                     // train: bc | dagger | reinforce
  std::string policy;                   // mlp | gaussian | autoregressive
  std::string train;                    // main: behavior_cloning | dagger
  std::string task;                     // main: behavior_cloning | dagger | policy_gradient
  std::string preset;                   // "" | handout
  std::string dataset;                  // --dataset F.h5|F.npz
  int expert_episodes = -1;             // --expert-episodes N (-1 = the config's)
  std::vector<std::string> configs;     // --config F (JSON object), applied in order
  std::vector<std::string> sets;        // --set key=value, applied after the config files
  std::int64_t seed = 0;                // --seed S (default 0: weights, data order, demonstrations, evaluation)
  std::string out;                      // --out runs/NAME ("" = runs/<alias name>)
  bool help_config = false;             // --help-config: list the algo's keys with their defaults
  std::vector<std::string> env_params;  // --env-param KEY=VALUE
  std::string resume;                   // --resume runs/NAME: continue that run from its resume.ckpt
  int resume_every = 0;                 // --resume-every N: snapshot every N epochs/rounds/iterations (0 = every 10 s)
  int video = 0;                        // --video [N]: film the first N final-evaluation episodes (0 = none)
  std::string progress = "auto";        // --progress auto|bar|plain|off (stderr)
  std::vector<std::string> command;     // the command line after `mimic` (recorded in the snapshot for --resume)
};

// `--video` alone films this many evaluation episodes.
inline constexpr int kDefaultVideoEpisodes = 3;

// Adds the options shared by train and main.
inline void add_common_train_flags(CLI::App& app, TrainFlags& f) {
  app.add_option("--dataset", f.dataset,
                 "demonstrations: mimic/Minari HDF5 or NumPy .npz (default: collect with the env's expert)");
  app.add_option("--expert-episodes", f.expert_episodes, "demonstration episodes collected with the env's expert");
  app.add_option("--config", f.configs, "JSON object of config keys (repeatable)");
  app.add_option("--set", f.sets, "config override key=value (repeatable; see --help-config)");
  app.add_option("--seed", f.seed, "seed of weights, data order, demonstrations and evaluation (default 0)");
  app.add_option("--out", f.out, "run folder (default runs/<name>)");
  app.add_option("--preset", f.preset,
                 "'handout': the exact 571 DAgger setting (3 x 1000 hidden, 400 epochs/iteration)");
  app.add_option("--env-param", f.env_params, "env-specific option KEY=VALUE (repeatable)");
  app.add_flag("--help-config", f.help_config, "list every config key of the algorithm with its default and exit");
  app.add_option("--resume", f.resume,
                 "continue runs/NAME from its last snapshot (runs/NAME/resume.ckpt), bitwise as if never interrupted; "
                 "alone, or with the run's own flags");
  app.add_option(
      "--resume-every", f.resume_every,
      "write runs/NAME/resume.ckpt every N epochs / DAgger rounds / REINFORCE iterations (default 0: every 10 s)");
  app.add_option("--video", f.video,
                 "film the first N episodes of the final evaluation as runs/NAME/videos/eval_000.mp4, ... "
                 "(needs ffmpeg; --video alone: " +
                     std::to_string(kDefaultVideoEpisodes) + ")")
      ->expected(0, 1)
      ->default_str(std::to_string(kDefaultVideoEpisodes))
      ->check(CLI::NonNegativeNumber);
  app.add_option(
      "--progress", f.progress,
      "progress on stderr: auto (a bar with rate and ETA on a terminal, plain lines otherwise) | bar | plain | off");
}

// `mimic train`: resolves --env/--algo/--policy and runs. Returns the exit status.
int run_train_command(const TrainFlags& flags);
// `mimic main`: resolves the handout aliases (--env/--train/--policy or --task) and runs.
int run_main_command(const TrainFlags& flags);

// --resume (train-resume.cpp): the command line without its --resume flag, as a snapshot records it.
std::vector<std::string> resumable_command(const std::vector<std::string>& command);
// `mimic train|main --resume runs/NAME` alone: reruns the snapshot's recorded command with --resume.
int resume_alone(const TrainFlags& flags);

}  // namespace mimic_cli
