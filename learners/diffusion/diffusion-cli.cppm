module;
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>
export module mimic.learners.diffusion:cli;
import mimic.core;
import mimic.checkpoint;
import mimic.policies;
import :run;

// Entry points for the `mimic` executable: `mimic train --algo diffusion --policy diffusion`, the
// handout alias `mimic main --env pointmaze --train diffusion --policy diffusion`, and what
// `mimic eval` needs to evaluate a saved diffusion checkpoint like any other (its sampler flags and
// the run's evaluation streams). Flags arrive parsed; run_cli prints and returns an exit code.
export namespace mimic::learners::diffusion {

/// Flags of a diffusion training command.
struct CliArgs {
  std::string env;                  // registry name (main: "pointmaze" → pointmaze-course, "reacher" → reacher-v4)
  std::string recipe;               // "course" | "maniskill"; "" = course on pointmaze-course, maniskill elsewhere
  std::string sampler = "ddpm";     // evaluation sampler: ddpm | ddim
  int sampling_steps = 10;          // DDIM steps
  int expert_episodes = -1;         // demonstrations (-1 = the default for the env)
  std::uint64_t seed = 0;
  std::string out;                  // run folder ("" = runs/<name>)
  std::vector<std::string> sets;    // key=value overrides (see diffusion_config_keys)
  bool alias = false;               // invoked as the handout's `mimic main` command
  std::string resume;               // --resume runs/NAME: continue from its resume.ckpt
  int resume_every = 0;             // --resume-every N: a snapshot every N steps (0 = every 10 s)
  int video = 0;                    // --video N: film the first N final-evaluation episodes (0 = none)
  std::vector<std::string> command; // the command line after `mimic` (recorded in the snapshot)
};

/// "key  default  meaning" lines for --help-config.
std::string diffusion_config_keys();
/// Trains and evaluates; handout lines and the summary on stdout, progress on stderr. With
/// args.video > 0 the first episodes of the final evaluation are filmed as out/videos/eval_000.mp4, …
/// (mimic.learners.cli's record_eval_videos on the evaluation's own streams, one "video: …" line on
/// stderr each). Returns 0, or 2 with one line on stderr for bad input (unknown env, recipe, sampler
/// or --set key, a bad --resume, --video without ffmpeg or a renderer).
int run_cli(const CliArgs& args);

/// `mimic eval`'s sampler flags for a diffusion checkpoint; empty / 0 = the run's choice.
struct EvalSampling {
  std::string sampler;  // "" | ddpm | ddim
  int steps = 0;        // DDIM steps (0 = the run's, else 10)
  bool bf16 = false;    // bfloat16 weights (or the run's choice)
  /// True when any flag was given.
  [[nodiscard]] bool given() const { return !sampler.empty() || steps != 0 || bf16; }
};
/// Sets the policy's sampler from the flags, falling back to the run's evaluation sampler recorded
/// in the checkpoint metadata (eval_sampler, eval_sampling_steps, eval_bf16), else DDPM; a bad name
/// or a step count outside 1..num_train_steps is ErrorCode::invalid_argument.
core::Expected<void> configure_sampling(policies::DiffusionPolicy& policy, const checkpoint::Checkpoint& ckpt,
                                        const EvalSampling& flags);

/// A checkpoint file and the policy it holds, ready to act.
struct LoadedPolicy {
  checkpoint::Checkpoint ckpt;               // the file's contents (metadata: env, episode_length, …)
  std::unique_ptr<policies::Policy> policy;  // any kind; a diffusion policy has its sampler configured
};
/// Reads `path` and makes its policy: a diffusion policy takes its sampler from `flags` (else the
/// run's, see configure_sampling); for any other kind, given sampler flags are invalid_argument.
/// Errors name the path. Shared by mimic eval, render and serve.
core::Expected<LoadedPolicy> load_policy_checkpoint(const std::string& path, const EvalSampling& flags);

/// The final evaluation's streams of a diffusion run with seed `seed`: run() resets the envs from
/// env_seed and samples episode k from Rng(policy_seed).split(k), so `mimic eval --seed S` with
/// these reproduces the run's summary lines.
struct EvalStreams {
  std::uint64_t env_seed = 0;
  std::uint64_t policy_seed = 0;
};
EvalStreams final_eval_streams(std::uint64_t seed);

/// Checkpoint metadata of a run: env, episode_length, eval_episodes, seed and the evaluation
/// sampler, so `mimic eval|render --checkpoint` need no other flags.
std::map<std::string, std::string> checkpoint_metadata(const RunOptions& options);
/// save_policy with the run's checkpoint_metadata.
core::Expected<void> save_run_policy(const std::string& path, const policies::DiffusionPolicy& policy,
                                     std::span<const float> raw_weights, const RunOptions& options);

/// runs/NAME/config.json of a diffusion run: env, algo, policy, course, architecture and the
/// resolved recipe and run options ("config"), the --set overrides and --resume-every.
std::string run_config_json(const CliArgs& args, const RunOptions& options);
/// Writes run_config_json to options.out_dir/config.json atomically.
core::Expected<void> write_run_config(const CliArgs& args, const RunOptions& options);

}  // namespace mimic::learners::diffusion
