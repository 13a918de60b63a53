// `mimic eval --checkpoint C [--episodes 100] [--deterministic|--stochastic] [--seed S]
// [--sampler ddpm|ddim] [--sampling-steps K]`: the course evaluation protocol on a saved policy of
// any kind (diffusion checkpoints too, through policies::DiffusionActor), with the 95 % Wilson
// interval of the success rate (and, for envs with routes, the route split of the successes on stderr).
#include "parse_args.h"

#include <cstdint>
#include <cstdio>
#include <string>
import mimic.core;
import mimic.checkpoint;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.diffusion;
import mimic.learners.cli;

namespace {
namespace core = mimic::core;
namespace cli = mimic::learners::cli;
namespace L = mimic::learners;
namespace pol = mimic::policies;
namespace reg = mimic::envs::registry;
namespace diff = mimic::learners::diffusion;

int run(int argc, char** argv) {
  CLI::App app{"Evaluate a trained policy with the course protocol (summary lines + Wilson interval).", "mimic eval"};
  std::string path, env_name;
  int episodes = 0, length = 0;
  bool deterministic = false, stochastic = false, quiet = false;
  std::int64_t seed = 0;
  app.add_option("--checkpoint", path, "a checkpoint written by mimic train (runs/NAME/final.ckpt)")->required();
  app.add_option("--episodes", episodes, "evaluation episodes (default: the run's, 100 for the course)");
  app.add_flag("--deterministic", deterministic, "act with the mean / most likely action");
  app.add_flag("--stochastic", stochastic, "sample actions (the 579 protocol)");
  app.add_option("--seed", seed,
                 "evaluation seed (default 0; the same seed as training reproduces its final evaluation)");
  app.add_option("--env", env_name, "env to evaluate in (default: the one the policy was trained on)");
  app.add_option("--episode-length", length, "step cap (default: the run's)");
  app.add_flag("--quiet", quiet, "omit the per-episode 'test k' lines");
  diff::EvalSampling sampling;
  app.add_option("--sampler", sampling.sampler,
                 "diffusion checkpoints: ddpm | ddim (default: the run's evaluation sampler)");
  app.add_option("--sampling-steps", sampling.steps, "diffusion checkpoints: DDIM steps (default: the run's, else 10)");
  app.add_flag("--bf16", sampling.bf16, "diffusion checkpoints: denoise with bfloat16 weights");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  if (deterministic && stochastic) {
    return cli::report(
        core::make_error(core::ErrorCode::invalid_argument, "--deterministic and --stochastic exclude each other"));
  }
  auto loaded = diff::load_policy_checkpoint(path, sampling);
  if (!loaded) return cli::report(loaded.error());
  const auto* ckpt = &loaded->ckpt;
  auto* policy = &loaded->policy;
  const bool diffusion = (*policy)->spec().kind == pol::PolicyKind::diffusion;
  if (env_name.empty()) env_name = cli::checkpoint_meta(*ckpt, "env");
  if (env_name.empty()) {
    return cli::report(
        core::make_error(core::ErrorCode::invalid_argument, "checkpoint " + path + ": names no env; pass --env"));
  }
  auto env = reg::make_env(env_name);
  if (!env) return cli::report(env.error());
  const auto& spec = (*env)->spec();
  if (spec.obs_dim != (*policy)->spec().obs_dim || spec.act_dim != (*policy)->spec().act_dim) {
    return cli::report(core::make_error(
        core::ErrorCode::mismatch, "checkpoint " + path + ": obs_dim " + std::to_string((*policy)->spec().obs_dim) +
                                       " / act_dim " + std::to_string((*policy)->spec().act_dim) + " != env obs_dim " +
                                       std::to_string(spec.obs_dim) + " / act_dim " + std::to_string(spec.act_dim)));
  }
  L::EvalProtocol p;
  const std::string m_eps = cli::checkpoint_meta(*ckpt, "eval_episodes"),
                    m_len = cli::checkpoint_meta(*ckpt, "episode_length");
  p.episodes = episodes > 0 ? episodes : (m_eps.empty() ? 100 : std::stoi(m_eps));
  p.episode_length = length > 0 ? length : (m_len.empty() ? spec.max_steps : std::stoi(m_len));
  if (p.episode_length <= 0) {
    return cli::report(core::make_error(core::ErrorCode::invalid_argument,
                                        "env " + env_name + " has no time limit; pass --episode-length"));
  }
  p.deterministic = deterministic || (!stochastic && cli::checkpoint_meta(*ckpt, "eval_deterministic") == "true");
  p.rule = cli::checkpoint_meta(*ckpt, "eval_success") == "survived" ? L::SuccessRule::survived
                                                                     : L::SuccessRule::final_state;
  // The same streams `mimic train` uses for its final evaluation (kEvalEnv = 5, kEvalPolicy = 6;
  // a diffusion run's are its own), so the run's seed reproduces its final summary.
  p.env_seed = core::mix64(static_cast<std::uint64_t>(seed), 5);
  p.policy_seed = core::mix64(static_cast<std::uint64_t>(seed), 6);
  if (diffusion) {
    const auto streams = diff::final_eval_streams(static_cast<std::uint64_t>(seed));
    p.env_seed = streams.env_seed;
    p.policy_seed = streams.policy_seed;
  }
  // Envs with routes (pointmaze-course) report the route split of the successful episodes on
  // stderr, the line a training run prints after its final evaluation.
  if (auto info = reg::env_info(env_name); info) p.route_label = info->route_label;
  const auto r = L::evaluate(**env, **policy, p);
  if (!quiet) std::fputs(L::episode_lines(r).c_str(), stdout);
  std::fputs(L::summary_lines(r).c_str(), stdout);
  std::fputs(L::wilson_line(r).c_str(), stdout);
  std::fflush(stdout);
  std::fputs(L::routes_line(r).c_str(), stderr);
  return 0;
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"eval", "evaluate a checkpoint with the course protocol and a Wilson interval", &run});

}  // namespace
