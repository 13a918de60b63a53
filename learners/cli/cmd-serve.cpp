// `mimic serve --env E [--checkpoint C]`: the JSON-lines step protocol on stdin/stdout (README
// "mimic serve"); with --checkpoint the trained policy (any kind, diffusion too) answers "policy".
#include "parse_args.h"

#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>
import mimic.core;
import mimic.checkpoint;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.policies;
import mimic.learners.diffusion;
import mimic.learners.cli;

namespace {
namespace cli = mimic::learners::cli;
namespace core = mimic::core;
namespace pol = mimic::policies;

int run(int argc, char** argv) {
  CLI::App app{
      "Serve one env over JSON lines: one request per line on stdin, exactly one reply per line on "
      "stdout (commands spec, reset, step, get_state, set_state, expert, policy, close; README \"mimic serve\").",
      "mimic serve"};
  cli::EnvFlags flags;
  std::uint64_t seed = 0;
  std::string checkpoint;
  bool deterministic = false, stochastic = false;
  mimic::learners::diffusion::EvalSampling sampling;
  mimic_cli::add_env_flags(app, flags, mimic_cli::ExpertFlags::options, /*env_required=*/false);
  app.add_option("--seed", seed,
                 "seed of the expert's and the policy's randomness until the first seeded reset (default 0)");
  app.add_option(
      "--checkpoint", checkpoint,
      "answer \"policy\" with a trained policy (a checkpoint of mimic train); --env then defaults to its env");
  app.add_flag("--deterministic", deterministic, "with --checkpoint: the mean / most likely action");
  app.add_flag("--stochastic", stochastic, "with --checkpoint: sample actions (default: the run's evaluation mode)");
  app.add_option("--sampler", sampling.sampler,
                 "diffusion checkpoints: ddpm | ddim (default: the run's evaluation sampler)");
  app.add_option("--sampling-steps", sampling.steps, "diffusion checkpoints: DDIM steps (default: the run's, else 10)");
  app.add_flag("--bf16", sampling.bf16, "diffusion checkpoints: denoise with bfloat16 weights");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  const auto bad = [](const std::string& what) {
    return cli::report(core::make_error(core::ErrorCode::invalid_argument, what));
  };
  if (deterministic && stochastic) return bad("--deterministic and --stochastic exclude each other");
  if (checkpoint.empty() && (deterministic || stochastic || sampling.given()))
    return bad("--deterministic, --stochastic, --sampler, --sampling-steps and --bf16 need --checkpoint");

  std::unique_ptr<pol::Policy> policy;
  std::string policy_name;
  pol::ActMode mode = pol::ActMode::sample;
  if (!checkpoint.empty()) {
    auto file = mimic::learners::diffusion::load_policy_checkpoint(checkpoint, sampling);
    if (!file) return cli::report(file.error());
    const auto* ckpt = &file->ckpt;
    auto* loaded = &file->policy;
    const auto meta = [&](const char* key) { return cli::checkpoint_meta(*ckpt, key); };
    if (flags.env.empty()) flags.env = meta("env");
    if (flags.max_steps == 0 && !meta("episode_length").empty())
      flags.max_steps = std::atoi(meta("episode_length").c_str());
    mode = deterministic || (!stochastic && meta("eval_deterministic") == "true") ? pol::ActMode::deterministic
                                                                                  : pol::ActMode::sample;
    policy_name = meta("policy").empty() ? std::string(pol::kind_name((*loaded)->spec().kind)) : meta("policy");
    policy = std::move(*loaded);
  }
  if (flags.env.empty()) return bad("--env is required (or --checkpoint naming one)");
  auto setup = cli::build_env(flags, false);
  if (!setup) return cli::report(setup.error());
  if (policy) {
    const auto& es = setup->env->spec();
    if (policy->spec().obs_dim != es.obs_dim || policy->spec().act_dim != es.act_dim) {
      return cli::report(core::make_error(core::ErrorCode::mismatch,
                                          "obs_dim " + std::to_string(policy->spec().obs_dim) + " / act_dim " +
                                              std::to_string(policy->spec().act_dim) + " != env obs_dim " +
                                              std::to_string(es.obs_dim) + " / act_dim " + std::to_string(es.act_dim))
                             .with_context("checkpoint " + checkpoint));
    }
  }
  cli::ServeTarget target;
  target.env = std::move(setup->env);
  target.expert = std::move(setup->expert);
  target.no_expert_reason = setup->no_expert_reason;
  target.goal_offset = setup->info.goal_offset;
  target.expert_seed = seed;
  if (policy) target.policy = std::make_unique<cli::PolicyActor>(std::move(policy), mode);
  target.policy_name = policy_name;
  std::ios::sync_with_stdio(false);
  cli::ServeSession session(std::move(target));
  return cli::serve_lines(session, std::cin, std::cout);
}

[[maybe_unused]] const bool kAdded = cli::add_command(
    {"serve", "drive one env over JSON lines on stdin/stdout (the language-neutral step protocol)", &run});

}  // namespace
