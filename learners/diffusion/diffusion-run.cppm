module;
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>
export module mimic.learners.diffusion:run;
import mimic.core;
import mimic.envs.api;
import mimic.policies;
import :chunks;
import :trainer;
import :resume;
import :records;

// The collect → train → evaluate pipeline behind `mimic train --algo diffusion` and the handout's
// `mimic main --env pointmaze --train diffusion --policy diffusion`.
export namespace mimic::learners::diffusion {

/// Everything a diffusion run needs besides the env.
struct RunOptions {
  std::string env = "pointmaze-course";
  std::string expert_mode;  // "" = the env's default expert ("two-route" for multimodal data)
  Recipe recipe = course_recipe();
  int demo_episodes = 200;          // expert demonstrations collected when no dataset is given
  int eval_episodes = 100;          // final evaluation
  int periodic_eval_episodes = 20;  // periodic evaluations (recipe.eval_every), another prefix
  policies::SamplerKind sampler = policies::SamplerKind::ddpm;
  int sampling_steps = 10;  // DDIM steps
  std::uint64_t seed = 0;
  std::string out_dir;             // runs/NAME; empty = nothing written
  std::string handout_checkpoint;  // the final checkpoint again as out_dir/<name>.ckpt ("" = none), like
                                   // the other `mimic main` aliases (diffusion_pointmaze_diffusion_final)
  bool print_tests = true;         // the course's per-episode "test k, success …, reward …" lines
  bool bf16 = false;               // evaluate with bfloat16 weights (UnetInfer's bf16 path)
  Resume* resume = nullptr;        // --resume snapshots (diffusion-resume.cpp); null = none
  Records* records = nullptr;      // metrics.csv rows (diffusion-records.cpp); null = none
};

/// Per-episode outcome of an evaluation.
struct EvalResult {
  int episodes = 0;
  int successes = 0;
  double success_rate = 0;
  double avg_reward_success = 0;  // Σ returns of successes / max(successes, 1)
  double avg_reward_all = 0;
  std::vector<std::uint8_t> success;  // (episodes)
  std::vector<double> returns;        // (episodes)
  std::vector<std::string> routes;    // (episodes) pointmaze-course route labels, else empty
  std::int64_t chunks = 0;            // chunks sampled
  std::int64_t network_calls = 0;     // batched network calls (one per denoising step)
};

/// Rolls the expert for `episodes` episodes in one vector env (env i seeded Rng(seed).split(i));
/// `routes` (optional) receives pointmaze-course route labels.
std::vector<Demo> collect_demos(const envs::Env& env, envs::Expert& expert, int episodes, std::uint64_t seed,
                                std::vector<std::string>* routes = nullptr);

/// Evaluates `policy` on `episodes` episodes, all envs in one vector env, denoised in batches
/// (one network call per denoising step for every env that re-plans). Episodes end on
/// termination or truncation; success is the env's course criterion at the final state.
EvalResult evaluate(const envs::Env& env, policies::DiffusionPolicy& policy, int episodes, std::uint64_t seed,
                    bool classify_routes = false, std::ostream* test_lines = nullptr);

/// Writes the course's three summary lines (docs/algorithms.md §8.4).
void print_summary(std::ostream& out, const EvalResult& r);

/// A finished run.
struct RunResult {
  EvalResult eval;                       // the final evaluation
  std::vector<std::string> demo_routes;  // routes of the demonstrations (pointmaze-course)
  double final_loss = 0;
  std::int64_t steps = 0;
  double train_seconds = 0, eval_seconds = 0;
};

/// Collects demonstrations, trains with options.recipe, evaluates (periodically and at the end,
/// with the EMA weights when the recipe has EMA) and writes the checkpoint under out_dir.
/// Handout lines and the summary go to `out`, progress to `log`.
core::Expected<RunResult> run(const RunOptions& options, std::ostream& out, std::ostream& log);

/// Saves a policy (evaluation weights under their state_dict names, `raw` weights when given
/// under "raw.<name>", min–max statistics, spec) to `path` atomically.
core::Expected<void> save_policy(const std::string& path, const policies::DiffusionPolicy& policy,
                                 std::span<const float> raw_weights = {});
/// Loads a policy saved by save_policy.
core::Expected<std::unique_ptr<policies::DiffusionPolicy>> load_policy(const std::string& path);

}  // namespace mimic::learners::diffusion
