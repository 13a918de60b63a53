// `mimic render --env E [--expert | --checkpoint C] --episodes k --seed S --out video.mp4|video.gif|frames/`.
#include "parse_args.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <tuple>
#include <vector>
import mimic.core;
import mimic.checkpoint;
import mimic.policies;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.envs.render;
import mimic.learners.diffusion;
import mimic.learners.cli;

namespace {
namespace cli = mimic::learners::cli;
namespace envs = mimic::envs;
namespace render = mimic::envs::render;
namespace core = mimic::core;
namespace pol = mimic::policies;

int run(int argc, char** argv) {
  CLI::App app{
      "Render episodes top-down (cairo) at the env's frame rate: an .mp4 (H.264, yuv420p) or .gif via the "
      "ffmpeg binary, or PNG frames into a directory. One frame for each reset and each step.",
      "mimic render"};
  cli::EnvFlags flags;
  int episodes = 1, size = 480, fps = 0;
  std::uint64_t seed = 0;
  std::string out;
  std::string checkpoint;
  bool deterministic = false, stochastic = false;
  mimic_cli::add_env_flags(app, flags, mimic_cli::ExpertFlags::flag_and_options, /*env_required=*/false);
  app.add_option("--checkpoint", checkpoint,
                 "act with a trained policy (a checkpoint of mimic train); --env then defaults to the policy's env and "
                 "--max-steps to its episode length");
  app.add_flag("--deterministic", deterministic, "with --checkpoint: the mean / most likely action");
  app.add_flag("--stochastic", stochastic, "with --checkpoint: sample actions (default: the run's evaluation mode)");
  app.add_option("--episodes", episodes, "number of episodes (default 1)")->check(CLI::PositiveNumber);
  app.add_option(
      "--seed", seed,
      "seed of the first reset (later episodes continue its stream), the expert and the random actions (default 0)");
  app.add_option("--out", out, "output: FILE.mp4, FILE.gif, or DIR/ for frame_000000.png, ...")->required();
  app.add_option("--size", size, "frame width and height in pixels, even, >= 480 recommended (default 480)");
  app.add_option("--fps", fps, "frames per second (default 0 = the env's render_fps)");
  mimic::learners::diffusion::EvalSampling sampling;
  app.add_option("--sampler", sampling.sampler,
                 "diffusion checkpoints: ddpm | ddim (default: the run's evaluation sampler)");
  app.add_option("--sampling-steps", sampling.steps, "diffusion checkpoints: DDIM steps (default: the run's, else 10)");
  app.add_flag("--bf16", sampling.bf16, "diffusion checkpoints: denoise with bfloat16 weights");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;

  auto format = render::format_for_path(out);
  if (!format) return cli::report(format.error());
  const auto bad = [](const std::string& what) {
    return cli::report(core::make_error(core::ErrorCode::invalid_argument, what));
  };
  if (flags.expert && !checkpoint.empty()) return bad("--expert and --checkpoint exclude each other");
  if (deterministic && stochastic) return bad("--deterministic and --stochastic exclude each other");
  std::unique_ptr<envs::Expert> policy_actor;
  if (!checkpoint.empty()) {
    auto file = mimic::learners::diffusion::load_policy_checkpoint(checkpoint, sampling);
    if (!file) return cli::report(file.error());
    const auto* ckpt = &file->ckpt;
    auto* policy = &file->policy;
    if (flags.env.empty()) flags.env = cli::checkpoint_meta(*ckpt, "env");
    if (flags.env.empty()) return bad("checkpoint " + checkpoint + ": names no env; pass --env");
    if (flags.max_steps == 0) {
      const std::string length = cli::checkpoint_meta(*ckpt, "episode_length");
      if (!length.empty()) flags.max_steps = std::atoi(length.c_str());
    }
    const bool det = deterministic || (!stochastic && cli::checkpoint_meta(*ckpt, "eval_deterministic") == "true");
    policy_actor = std::make_unique<cli::PolicyActor>(std::move(*policy),
                                                      det ? pol::ActMode::deterministic : pol::ActMode::sample);
  } else if (deterministic || stochastic || sampling.given()) {
    return bad("--deterministic, --stochastic, --sampler, --sampling-steps and --bf16 need --checkpoint");
  }
  if (flags.env.empty()) return bad("--env is required (or --checkpoint naming one)");
  auto setup = cli::build_env(flags, flags.expert);
  if (!setup) return cli::report(setup.error());
  if (policy_actor) {
    // The policy must fit the env it is rendered in (sizes are always called obs_dim / act_dim).
    const pol::PolicySpec& ps = static_cast<cli::PolicyActor*>(policy_actor.get())->spec();
    const envs::EnvSpec& es = setup->env->spec();
    for (const auto& [what, have, want] :
         {std::tuple{"obs_dim", ps.obs_dim, es.obs_dim}, std::tuple{"act_dim", ps.act_dim, es.act_dim}}) {
      if (have != want) {
        return cli::report(core::make_error(core::ErrorCode::mismatch, std::string(what) + " " + std::to_string(have) +
                                                                           " != env " + what + " " +
                                                                           std::to_string(want))
                               .with_context("checkpoint " + checkpoint));
      }
    }
  }
  const envs::Env& env = *setup->env;
  const envs::EnvSpec& spec = env.spec();
  auto renderer = render::Renderer::create(setup->info, spec, size, size);
  if (!renderer) return cli::report(renderer.error());
  if (fps <= 0) fps = spec.render_fps > 0 ? spec.render_fps : 30;

  const bool dir = *format == render::VideoFormat::png_frames;
  auto target = cli::AtomicOutput::create(out, dir);
  if (!target) return cli::report(target.error());
  auto sink = render::FrameSink::open(target->temp_path(), *format, size, size, fps);
  if (!sink) return cli::report(sink.error());

  envs::EnvData data = env.make_data(1);
  std::vector<double> action(static_cast<std::size_t>(spec.act_dim));
  core::Rng action_rng(core::mix64(seed, 0x72656e646572ull));  // "render": random actions' own stream
  envs::Expert* expert = policy_actor ? policy_actor.get() : flags.expert ? setup->expert.get() : nullptr;
  if (expert) expert->prepare(1, seed);
  int successes = 0;
  for (int k = 0; k < episodes; ++k) {
    if (k == 0) {
      env.reset(data, seed);
    } else {
      env.reset_env(data, 0);
    }
    if (expert) expert->begin_episode(0, env.obs(data, 0));
    render::Overlay overlay{.episode = k, .step = 0, .episode_return = 0.0, .success = data.success[0] != 0};
    if (auto w = sink->write(renderer->draw(data, 0, overlay)); !w) return cli::report(w.error());
    while (true) {
      if (expert) {
        expert->act(0, env.obs(data, 0), action);
      } else {
        envs::random_actions(spec, action_rng, action);
      }
      env.step(data, action);
      overlay.step += 1;
      overlay.episode_return += data.reward[0];
      overlay.success = data.success[0] != 0;
      if (auto w = sink->write(renderer->draw(data, 0, overlay)); !w) return cli::report(w.error());
      if (data.terminated[0] || data.truncated[0]) break;
    }
    successes += overlay.success ? 1 : 0;
  }
  if (auto done = sink->finish(); !done) return cli::report(done.error().with_context(out));
  if (auto done = target->commit(); !done) return cli::report(done.error());
  std::printf("wrote %s: %d episode(s), %d frames, %dx%d at %d fps, %d/%d successful\n", out.c_str(), episodes,
              sink->frames(), size, size, fps, successes, episodes);
  return 0;
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"render", "render episodes top-down to .mp4, .gif or PNG frames", &run});

}  // namespace
