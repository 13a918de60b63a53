module;
#include <cstdint>
#include <string>
#include <vector>
export module mimic.learners.cli:video;
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.policies;
#ifdef MIMIC_CLI_HAVE_TRAINING
import mimic.learners.common; // film_evaluation's EvalProtocol and its python_repr lines
#endif

export namespace mimic::learners::cli {

/// `--video [N]`: which evaluation episodes are filmed and where (runs/NAME/videos/).
struct VideoOptions {
  int episodes = 0;            // episodes of the evaluation batch (the protocol's count)
  int record = 3;              // the first `record` of them are filmed (≤ episodes)
  int episode_length = 0;      // the protocol's step cap
  std::uint64_t env_seed = 0;  // the protocol's streams: the filmed episodes are the evaluation's own
  std::uint64_t policy_seed = 0;
  bool deterministic = false;
  int size = 480;   // frame width and height (even)
  int fps = 0;      // 0 = the env's render_fps
  std::string dir;  // output folder, created when missing
};

/// One filmed episode.
struct VideoEpisode {
  std::string path;  // dir/eval_000.mp4, ...
  int frames = 0;    // one for the reset and one per step
  int length = 0;    // steps
  double episode_return = 0.0;
  bool success = false;  // the env's success flag at the last step
};

/// Whether --video can work for this env here (ffmpeg on PATH, a renderer for the env's family);
/// checked before a run writes anything.
core::Expected<void> check_video_support(const envs::registry::EnvInfo& info, const envs::EnvSpec& spec);

/// Films the first `record` episodes of an evaluation as .mp4 files (cairo frames piped to ffmpeg,
/// each written to a temporary sibling and renamed into place when complete). The whole batch of
/// `episodes` is rolled out exactly as mimic.learners.common's rollout does for an evaluation (one
/// reset with env_seed, policy stream k = Rng(policy_seed).split(k), the running episodes acting as
/// one dense batch), so the films show the episodes the `test k` lines report. A missing ffmpeg or
/// a renderer-less env is an error naming the cause.
core::Expected<std::vector<VideoEpisode>> record_eval_videos(const envs::Env& env, const envs::registry::EnvInfo& info,
                                                             policies::Policy& policy, const VideoOptions& options);

/// check_video_support for the registry env `env`, which must also have a time limit (the films'
/// step cap); what a `--video` run checks before it writes anything.
core::Expected<void> check_video_env(const std::string& env);

#ifdef MIMIC_CLI_HAVE_TRAINING
/// `--video N` of a training run: films the first `record` episodes of the evaluation `protocol`
/// (its episodes, step cap, streams and act mode; 480 x 480 at the env's rate) into `dir`, and prints
/// one "video: PATH (test k, success S, reward R, F frames)" line per film on stderr.
core::Expected<void> film_evaluation(const envs::Env& env, const envs::registry::EnvInfo& info,
                                     policies::Policy& policy, const learners::EvalProtocol& protocol, int record,
                                     const std::string& dir);
#endif

}  // namespace mimic::learners::cli
