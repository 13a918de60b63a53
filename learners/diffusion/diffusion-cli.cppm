module;
#include <cstdint>
#include <functional>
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

/// The final evaluation's streams of a diffusion run with seed `seed`: run() resets the envs from
/// env_seed and samples episode k from Rng(policy_seed).split(k), so `mimic eval --seed S` with
/// these reproduces the run's summary lines.
struct EvalStreams {
  std::uint64_t env_seed = 0;
  std::uint64_t policy_seed = 0;
};
EvalStreams final_eval_streams(std::uint64_t seed);

/// What `--video` films once a run has finished: the first `record` episodes of its final
/// evaluation, replayed from `checkpoint` (its sampler from the checkpoint metadata) on `streams`.
struct FinalEvaluation {
  std::string env;         // registry name
  std::string checkpoint;  // out_dir/final.ckpt
  std::string dir;         // out_dir/videos
  int episodes = 0;        // the final evaluation's episode count
  int record = 0;          // films wanted (CliArgs::video)
  EvalStreams streams;     // the final evaluation's streams (final_eval_streams(seed))
};

/// `--video` as the command layer supplies it: the recorder lives in mimic.learners.cli, above the
/// learners. Both are called only when CliArgs::video > 0 and must then be set.
struct VideoHooks {
  std::function<core::Expected<void>(const std::string& env)> check;  // before anything is written
  std::function<core::Expected<void>(const FinalEvaluation&)> film;   // after eval.json, before the plots
};

/// Flags of a diffusion training command.
struct CliArgs {
  std::string env;               // registry name (main: "pointmaze" → pointmaze-course, "reacher" → reacher-v4)
  std::string recipe;            // "course" | "maniskill"; "" = course on pointmaze-course, maniskill elsewhere
  std::string sampler = "ddpm";  // evaluation sampler: ddpm | ddim
  int sampling_steps = 10;       // DDIM steps
  int expert_episodes = -1;      // demonstrations (-1 = the default for the env)
  std::uint64_t seed = 0;
  std::string out;                   // run folder ("" = runs/<name>)
  std::vector<std::string> sets;     // key=value overrides (see diffusion_config_keys)
  bool alias = false;                // invoked as the handout's `mimic main` command
  std::string resume;                // --resume runs/NAME: continue from its resume.ckpt
  int resume_every = 0;              // --resume-every N: a snapshot every N steps (0 = every 10 s)
  int video = 0;                     // --video N: film the first N final-evaluation episodes (0 = none)
  std::vector<std::string> command;  // the command line after `mimic` (recorded in the snapshot)
};

/// "key  default  meaning" lines for --help-config.
std::string diffusion_config_keys();
/// Trains and evaluates; handout lines and the summary on stdout, progress on stderr. With
/// args.video > 0, video.check vets the env before anything is written and video.film films the
/// first episodes of the final evaluation (the `mimic` command passes mimic.learners.cli's
/// recorder: out/videos/eval_000.mp4, …, one "video: …" line on stderr each). Returns 0, or 2 with
/// one line on stderr for bad input (unknown env, recipe, sampler or --set key, a bad --resume, a
/// failed video check or film).
int run_cli(const CliArgs& args, const VideoHooks& video = {});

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
