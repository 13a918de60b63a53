module;
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>
module mimic.learners.diffusion;
import mimic.core;
import mimic.envs.registry;
import mimic.policies;

namespace mimic::learners::diffusion {

namespace {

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
};

// Per-env defaults sized for ≤ 15 minutes on one core (training plus a 100-episode evaluation).
void env_defaults(const std::string& env, RunOptions& o) {
  if (env == "pointmaze-course") {
    o.demo_episodes = 200;
  } else if (env.rfind("reacher", 0) == 0) {
    o.demo_episodes = 200;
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
    if (k == "epochs") o.recipe.epochs = std::stoi(v);
    else if (k == "total_iters") o.recipe.total_iters = std::stoll(v);
    else if (k == "batch_size") o.recipe.batch_size = std::stoi(v);
    else if (k == "lr") o.recipe.lr = std::stod(v);
    else if (k == "expert_episodes") o.demo_episodes = std::stoi(v);
    else if (k == "eval_episodes") o.eval_episodes = std::stoi(v);
    else if (k == "eval_every") o.recipe.eval_every = std::stoll(v);
    else if (k == "periodic_eval_episodes") o.periodic_eval_episodes = std::stoi(v);
    else if (k == "expert_mode") o.expert_mode = v;
    else if (k == "ema") o.recipe.ema = std::stoi(v) != 0;
    else if (k == "bf16") o.bf16 = std::stoi(v) != 0;
    else if (k == "action_horizon") o.recipe.action_horizon = std::stoi(v);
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

int run_cli(const CliArgs& a) {
  RunOptions o;
  o.env = a.env;
  if (a.alias) {
    if (a.env == "pointmaze") o.env = "pointmaze-course";
    else if (a.env == "reacher") o.env = "reacher-v4";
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
  o.seed = a.seed;
  o.out_dir = !a.out.empty() ? a.out : "runs/diffusion_" + o.env + "_" + recipe;
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return bad("cannot create run folder " + o.out_dir + ": " + ec.message());
  if (a.alias) std::printf("using device cpu\n");
  std::fflush(stdout);
  auto res = run(o, std::cout, std::cerr);
  std::cout.flush();
  if (!res) return bad(res.error().message);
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

int eval_cli(const std::string& checkpoint, const std::string& env, int episodes, std::uint64_t seed,
             const std::string& sampler, int sampling_steps) {
  auto policy = load_policy(checkpoint);
  if (!policy) return bad(policy.error().message);
  if (env.empty()) return bad("eval: --env is required for a diffusion checkpoint");
  auto e = envs::registry::make_env(env);
  if (!e) return bad(e.error().message);
  if ((*e)->spec().obs_dim != (*policy)->spec().obs_dim || (*e)->spec().act_dim != (*policy)->spec().act_dim)
    return bad("checkpoint " + checkpoint + ": obs_dim/act_dim do not match env " + env);
  auto s = policies::parse_sampler(sampler);
  if (!s) return bad(s.error().message);
  (*policy)->set_sampler(*s, sampling_steps);
  const auto r = evaluate(**e, **policy, episodes, seed, env == "pointmaze-course", &std::cout);
  print_summary(std::cout, r);
  return 0;
}

}  // namespace mimic::learners::diffusion
