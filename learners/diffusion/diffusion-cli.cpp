module;
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>
module mimic.learners.diffusion;
import mimic.core;
import mimic.checkpoint;
import mimic.envs.registry;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.plot;

namespace mimic::learners::diffusion {

namespace {

// Atomic small-file write (temp + fsync + rename), so a killed run never leaves half a file.
core::Expected<void> write_text_file(const std::string& path, const std::string& text) {
  return checkpoint::write_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

int bad(const std::string& message) {
  std::fprintf(stderr, "%s\n", message.c_str());
  return 2;
}

struct Key {
  const char* name;
  const char* meaning;
};
constexpr Key kKeys[] = {
    {"epochs", "passes over the windows (course recipe; 0 with total_iters)"},
    {"total_iters", "optimiser steps (maniskill recipe)"},
    {"batch_size", "windows per step"},
    {"lr", "AdamW learning rate (peak of the warmup-cosine schedule)"},
    {"expert_episodes", "demonstrations collected with the env's expert"},
    {"eval_episodes", "final evaluation episodes"},
    {"eval_every", "periodic evaluation every N steps (0 = only at the end)"},
    {"periodic_eval_episodes", "episodes of each periodic evaluation"},
    {"expert_mode", "expert mode, e.g. two-route on pointmaze-course"},
    {"ema", "1 = evaluate and save the EMA weights"},
    {"action_horizon", "actions executed per sampled chunk before re-planning"},
    {"bf16", "1 = evaluate with bfloat16 weights (half the weight bytes per denoising step)"},
    {"down_dims", "U-Net channels per level, e.g. 64,128,256 (the course's network: 256,512,1024)"},
    {"embed_dim", "diffusion-step embedding size (the course's network: 256)"},
};

std::vector<int> int_list(const std::string& v) {
  std::vector<int> out;
  std::size_t start = 0;
  while (start <= v.size()) {
    const auto comma = v.find(',', start);
    std::size_t used = 0;
    const std::string item = v.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    out.push_back(std::stoi(item, &used));
    if (used != item.size()) throw std::invalid_argument(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// Per-env defaults sized for ≤ 15 minutes on one core (training plus a 100-episode evaluation).
void env_defaults(const std::string& env, RunOptions& o) {
  if (env == "pointmaze-course") {
    o.demo_episodes = 200;
  } else if (env.rfind("reacher", 0) == 0) {
    // Reacher needs broad target coverage to stop at the goal (success is the final distance): with
    // 1,000 course-expert episodes the maniskill recipe reached 0.97 (DDIM-10, seed 1); collecting them
    // is cheap because training length is counted in iterations, not epochs.
    o.demo_episodes = 1000;
  } else {
    o.demo_episodes = 100;
  }
}

core::Expected<void> apply_set(RunOptions& o, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos)
    return core::make_error(core::ErrorCode::invalid_argument, "--set expects key=value, got '" + kv + "'");
  const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
  try {
    if (k == "epochs")
      o.recipe.epochs = std::stoi(v);
    else if (k == "total_iters")
      o.recipe.total_iters = std::stoll(v);
    else if (k == "batch_size")
      o.recipe.batch_size = std::stoi(v);
    else if (k == "lr")
      o.recipe.lr = std::stod(v);
    else if (k == "expert_episodes")
      o.demo_episodes = std::stoi(v);
    else if (k == "eval_episodes")
      o.eval_episodes = std::stoi(v);
    else if (k == "eval_every")
      o.recipe.eval_every = std::stoll(v);
    else if (k == "periodic_eval_episodes")
      o.periodic_eval_episodes = std::stoi(v);
    else if (k == "expert_mode")
      o.expert_mode = v;
    else if (k == "ema")
      o.recipe.ema = std::stoi(v) != 0;
    else if (k == "bf16")
      o.bf16 = std::stoi(v) != 0;
    else if (k == "action_horizon")
      o.recipe.action_horizon = std::stoi(v);
    else if (k == "down_dims")
      o.recipe.down_dims = int_list(v);
    else if (k == "embed_dim")
      o.recipe.embed_dim = std::stoi(v);
    else {
      std::string valid;
      for (const auto& key : kKeys) valid += (valid.empty() ? "" : ", ") + std::string(key.name);
      return core::make_error(core::ErrorCode::invalid_argument,
                              "unknown config key '" + k + "' for algo diffusion; valid: " + valid);
    }
  } catch (const std::exception&) {
    return core::make_error(core::ErrorCode::invalid_argument, "--set " + kv + ": not a number");
  }
  return {};
}

}  // namespace

std::string diffusion_config_keys() {
  std::string s;
  for (const auto& k : kKeys) s += "  " + std::string(k.name) + ": " + k.meaning + "\n";
  return s;
}

int run_cli(const CliArgs& a, const VideoHooks& video) {
  RunOptions o;
  o.env = a.env;
  if (a.alias) {
    if (a.env == "pointmaze")
      o.env = "pointmaze-course";
    else if (a.env == "reacher")
      o.env = "reacher-v4";
  }
  if (auto info = envs::registry::env_info(o.env); !info) return bad(info.error().message);
  const std::string recipe = !a.recipe.empty() ? a.recipe : (o.env == "pointmaze-course" ? "course" : "maniskill");
  auto r = recipe_by_name(recipe);
  if (!r) return bad(r.error().message);
  o.recipe = *r;
  auto s = policies::parse_sampler(a.sampler);
  if (!s) return bad(s.error().message);
  o.sampler = *s;
  if (a.sampling_steps < 1 || a.sampling_steps > 100) return bad("--sampling-steps must be in 1..100");
  o.sampling_steps = a.sampling_steps;
  env_defaults(o.env, o);
  if (a.expert_episodes > 0) o.demo_episodes = a.expert_episodes;
  for (const auto& kv : a.sets)
    if (auto ok = apply_set(o, kv); !ok) return bad(ok.error().message);
  // Horizons and network sizes from --set are checked before anything is written.
  if (auto ok = policies::validate(spec_for(o.recipe, 1, 1)); !ok) return bad(ok.error().message);
  o.seed = a.seed;
  if (a.video > 0) {  // ffmpeg, a renderer and a time limit, before anything is written
    core::check(static_cast<bool>(video.check) && static_cast<bool>(video.film),
                "run_cli: --video needs both VideoHooks");
    if (auto ok = video.check(o.env); !ok) return bad(ok.error().describe());
  }
  o.out_dir = !a.resume.empty() ? a.resume : !a.out.empty() ? a.out : "runs/diffusion_" + o.env + "_" + recipe;
  // The handout alias also saves its checkpoint under the handout's name (579: policy_env_train_final).
  if (a.alias) o.handout_checkpoint = handout_checkpoint_name("diffusion", a.env, "diffusion");
  // Snapshots for --resume (every --resume-every steps, else every 10 s); the snapshot of a
  // resumed run is read and checked before anything is written.
  Resume snapshots(o.out_dir, a.resume_every, a.command);
  if (!a.resume.empty())
    if (auto ok = snapshots.load(); !ok) return bad(ok.error().describe());
  o.resume = &snapshots;
  Records records(o.out_dir);  // metrics.csv, part of every snapshot
  snapshots.attach(&records);
  o.records = &records;
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return bad("cannot create run folder " + o.out_dir + ": " + ec.message());
  if (auto ok = write_run_config(a, o); !ok) return bad(ok.error().describe());
  if (a.alias) std::printf("using device cpu\n");
  std::fflush(stdout);
  auto res = run(o, std::cout, std::cerr);
  std::cout.flush();
  if (!res) return bad(res.error().message);
  snapshots.finish();
  // eval.json like every other run (success rate with its Wilson interval); a finished run is
  // recognised by it (--resume then says the run has finished).
  const auto& ev = res->eval;
  const auto summary = summarize(ev.returns, ev.success, std::vector<int>(ev.returns.size(), 0));
  if (auto ok = records.final_eval(ev.success_rate, ev.avg_reward_all); !ok) return bad(ok.error().describe());
  if (auto ok = write_text_file(o.out_dir + "/eval.json", eval_json(summary, o.seed)); !ok)
    return bad(ok.error().describe());
  // --video: the first episodes of the final evaluation, filmed from final.ckpt on the evaluation's
  // own streams, so film k is the episode the `test k` line reports.
  if (a.video > 0) {
    const FinalEvaluation final_eval{.env = o.env,
                                     .checkpoint = o.out_dir + "/final.ckpt",
                                     .dir = o.out_dir + "/videos",
                                     .episodes = o.eval_episodes,
                                     .record = a.video,
                                     .streams = final_eval_streams(o.seed)};
    if (auto ok = video.film(final_eval); !ok) return bad(ok.error().describe());
  }
  // loss.png and success.png like every other run; a plot that cannot be drawn is reported but
  // does not fail a finished run.
  if (auto ok = plot::write_run_plots(o.out_dir); !ok)
    std::fprintf(stderr, "warning: %s\n", ok.error().describe().c_str());
  if (!res->demo_routes.empty()) {
    int l = 0, rr = 0;
    for (std::size_t i = 0; i < res->eval.routes.size(); ++i)
      if (res->eval.success[i]) {
        l += res->eval.routes[i] == "left";
        rr += res->eval.routes[i] == "right";
      }
    std::fprintf(stderr, "routes of successful episodes: left %d, right %d\n", l, rr);
  }
  return 0;
}

core::Expected<void> configure_sampling(policies::DiffusionPolicy& policy, const checkpoint::Checkpoint& ckpt,
                                        const EvalSampling& f) {
  auto meta = [&](const char* key) {
    const auto it = ckpt.metadata.find(key);
    return it == ckpt.metadata.end() ? std::string() : it->second;
  };
  const std::string name = !f.sampler.empty()              ? f.sampler
                           : !meta("eval_sampler").empty() ? meta("eval_sampler")
                                                           : "ddpm";
  auto kind = policies::parse_sampler(name);
  if (!kind) return kind.error();
  int steps = f.steps;
  if (steps == 0 && !meta("eval_sampling_steps").empty()) steps = std::atoi(meta("eval_sampling_steps").c_str());
  if (steps == 0) steps = 10;
  const int t = policy.spec().num_train_steps;
  if (steps < 1 || steps > t)
    return core::make_error(core::ErrorCode::invalid_argument,
                            "--sampling-steps " + std::to_string(steps) + " is outside 1.." + std::to_string(t));
  policy.set_sampler(*kind, steps);
  policy.set_bf16(f.bf16 || meta("eval_bf16") == "true");
  return {};
}

EvalStreams final_eval_streams(std::uint64_t seed) {
  // run(): evaluate(..., mix64(seed, 0xEEE)) resets the envs from that seed and samples episode i
  // from Rng(mix64(that, 0xD1F)).split(i) (diffusion-run.cpp).
  const std::uint64_t env_seed = core::mix64(seed, 0xEEE);
  return {env_seed, core::mix64(env_seed, 0xD1F)};
}

std::map<std::string, std::string> checkpoint_metadata(const RunOptions& o) {
  std::map<std::string, std::string> m = {
      {"env", o.env},
      {"recipe", o.recipe.name},
      {"eval_episodes", std::to_string(o.eval_episodes)},
      {"seed", std::to_string(o.seed)},
      {"eval_sampler", std::string(policies::sampler_name(o.sampler))},
      {"eval_sampling_steps", std::to_string(o.sampling_steps)},
      {"eval_bf16", o.bf16 ? "true" : "false"},
      {"eval_deterministic", "false"},
      {"eval_success", "final_state"},
  };
  if (auto env = envs::registry::make_env(o.env); env && (*env)->spec().max_steps > 0)
    m["episode_length"] = std::to_string((*env)->spec().max_steps);
  return m;
}

core::Expected<void> save_run_policy(const std::string& path, const policies::DiffusionPolicy& policy,
                                     std::span<const float> raw, const RunOptions& o) {
  return checkpoint::write_checkpoint(path, policies::diffusion_to_checkpoint(policy, raw, checkpoint_metadata(o)));
}

core::Expected<LoadedPolicy> load_policy_checkpoint(const std::string& path, const EvalSampling& flags) {
  auto ckpt = checkpoint::read_checkpoint(path);
  if (!ckpt) return ckpt.error();
  auto policy = policies::from_checkpoint(*ckpt);
  if (!policy) return policy.error().with_context("checkpoint " + path);
  if ((*policy)->spec().kind == policies::PolicyKind::diffusion) {
    auto& dp = static_cast<policies::DiffusionActor&>(**policy).diffusion();
    if (auto ok = configure_sampling(dp, *ckpt, flags); !ok) return ok.error().with_context("checkpoint " + path);
  } else if (flags.given()) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "--sampler, --sampling-steps and --bf16 apply to diffusion checkpoints only; " + path +
                                " holds a " + std::string(policies::kind_name((*policy)->spec().kind)) + " policy");
  }
  return LoadedPolicy{std::move(*ckpt), std::move(*policy)};
}

}  // namespace mimic::learners::diffusion
