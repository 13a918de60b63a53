module;
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <vector>
module mimic.learners.diffusion;
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.learners.common;
import mimic.policies;

namespace mimic::learners::diffusion {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Route names of (T x obs_dim) trajectories from the env's own labeller (pointmaze-course's
// corridors), reached through the registry so that this learner imports no concrete env;
// "unknown" for an env without one.
std::vector<std::string> routes_of(const envs::Env& env, const std::vector<std::vector<double>>& trajectories) {
  const auto info = envs::registry::env_info(env.spec().name);
  std::vector<std::string> out;
  for (const auto& t : trajectories) {
    out.push_back(info && info->route_label ? info->route_label(t, env.spec().obs_dim) : std::string("unknown"));
  }
  return out;
}

}  // namespace

std::vector<Demo> collect_demos(const envs::Env& env, envs::Expert& expert, int episodes, std::uint64_t seed,
                                std::vector<std::string>* routes) {
  const auto& spec = env.spec();
  const int d = spec.obs_dim, a = spec.act_dim;
  auto data = env.make_data(episodes);
  env.reset(data, seed);
  expert.prepare(episodes, core::mix64(seed, 0xE7));
  std::vector<Demo> demos(static_cast<std::size_t>(episodes));
  std::vector<std::uint8_t> done(static_cast<std::size_t>(episodes), 0);
  std::vector<double> actions(static_cast<std::size_t>(episodes) * a, 0.0);
  std::vector<std::vector<double>> traj(static_cast<std::size_t>(episodes));
  for (int i = 0; i < episodes; ++i) expert.begin_episode(i, env.obs(data, i));
  int live = episodes;
  while (live > 0) {
    for (int i = 0; i < episodes; ++i) {
      if (done[i]) continue;
      const auto o = env.obs(data, i);
      expert.act(i, o, std::span(actions).subspan(static_cast<std::size_t>(i) * a, a));
      auto& dm = demos[i];
      for (int k = 0; k < d; ++k) dm.obs.push_back(static_cast<float>(o[k]));
      for (int k = 0; k < a; ++k)
        dm.actions.push_back(static_cast<float>(actions[static_cast<std::size_t>(i) * a + k]));
      traj[i].insert(traj[i].end(), o.begin(), o.end());
      ++dm.length;
    }
    env.step(data, actions);
    for (int i = 0; i < episodes; ++i) {
      if (done[i] || !(data.terminated[i] || data.truncated[i])) continue;
      done[i] = 1;
      --live;
      const auto o = env.obs(data, i);  // the final observation (never windowed)
      for (int k = 0; k < d; ++k) demos[i].obs.push_back(static_cast<float>(o[k]));
      traj[i].insert(traj[i].end(), o.begin(), o.end());
    }
  }
  if (routes != nullptr) *routes = routes_of(env, traj);
  return demos;
}

EvalResult evaluate(const envs::Env& env, policies::DiffusionPolicy& policy, int episodes, std::uint64_t seed,
                    bool classify_routes, std::ostream* test_lines) {
  const auto& spec = env.spec();
  const int a = spec.act_dim;
  EvalResult r;
  r.episodes = episodes;
  auto data = env.make_data(episodes);
  env.reset(data, seed);
  policy.reset(episodes);
  const auto chunks0 = policy.chunks_sampled(), calls0 = policy.network_calls();
  std::vector<core::Rng> rngs;
  const core::Rng base(core::mix64(seed, 0xD1F));
  for (int i = 0; i < episodes; ++i) rngs.push_back(base.split(static_cast<std::uint64_t>(i)));
  std::vector<std::uint8_t> active(static_cast<std::size_t>(episodes), 1);
  std::vector<double> actions(static_cast<std::size_t>(episodes) * a, 0.0);
  r.success.assign(static_cast<std::size_t>(episodes), 0);
  r.returns.assign(static_cast<std::size_t>(episodes), 0.0);
  std::vector<std::vector<double>> traj(classify_routes ? static_cast<std::size_t>(episodes) : 0);
  int live = episodes;
  while (live > 0) {
    if (classify_routes)
      for (int i = 0; i < episodes; ++i)
        if (active[i]) {
          const auto o = env.obs(data, i);
          traj[i].insert(traj[i].end(), o.begin(), o.end());
        }
    policy.act(data.obs, episodes, actions, rngs, active);
    env.step(data, actions);
    for (int i = 0; i < episodes; ++i) {
      if (!active[i]) continue;
      r.returns[i] += data.reward[i];
      if (data.terminated[i] || data.truncated[i]) {
        active[i] = 0;
        --live;
        r.success[i] = data.success[i];
        if (classify_routes) {
          const auto o = env.obs(data, i);
          traj[i].insert(traj[i].end(), o.begin(), o.end());
        }
      }
    }
  }
  double sum_s = 0, sum_all = 0;
  for (int i = 0; i < episodes; ++i) {
    sum_all += r.returns[i];
    if (r.success[i]) {
      ++r.successes;
      sum_s += r.returns[i];
    }
    if (test_lines != nullptr)
      *test_lines << "test " << i << ", success " << python_bool(r.success[i] != 0) << ", reward "
                  << python_repr(r.returns[i]) << "\n";
  }
  r.success_rate = static_cast<double>(r.successes) / episodes;
  r.avg_reward_success = sum_s / std::max(r.successes, 1);
  r.avg_reward_all = sum_all / episodes;
  if (classify_routes) r.routes = routes_of(env, traj);
  r.chunks = policy.chunks_sampled() - chunks0;
  r.network_calls = policy.network_calls() - calls0;
  return r;
}

void print_summary(std::ostream& out, const EvalResult& r) {
  out << "Success rate:  " << python_repr(r.success_rate) << "\n";
  out << "Average reward (success only):  " << python_repr(r.avg_reward_success) << "\n";
  out << "Average reward (all):  " << python_repr(r.avg_reward_all) << "\n";
}

core::Expected<RunResult> run(const RunOptions& o, std::ostream& out, std::ostream& log) {
  auto env_or = envs::registry::make_env(o.env);
  if (!env_or) return env_or.error();
  const envs::Env& env = **env_or;
  const auto& es = env.spec();
  auto info = envs::registry::env_info(o.env);
  const bool is_course_maze = o.env == "pointmaze-course";
  envs::registry::ExpertOptions eo;
  eo.mode = o.expert_mode;
  // Demonstrations come from the course's expert network where the env has one (Reacher), as
  // for BC and DAgger (Reacher's first mode is the analytic controller, whose torques saturate
  // at ±1).
  if (eo.mode.empty() && info &&
      std::find(info->expert_modes.begin(), info->expert_modes.end(), "course-mlp") != info->expert_modes.end()) {
    eo.mode = "course-mlp";
  }
  auto expert = envs::registry::make_expert(o.env, eo);
  if (!expert) return expert.error();
  RunResult result;
  auto demos = collect_demos(env, **expert, o.demo_episodes, o.seed, is_course_maze ? &result.demo_routes : nullptr);
  std::int64_t steps_total = 0;
  for (const auto& dm : demos) steps_total += dm.length;
  log << "collected " << demos.size() << " expert episodes (" << steps_total << " steps) on " << o.env << "\n";

  auto spec = spec_for(o.recipe, es.obs_dim, es.act_dim);
  if (o.recipe.minmax_normalize) {
    std::vector<float> all_obs, all_act;
    for (const auto& dm : demos) {
      all_obs.insert(all_obs.end(), dm.obs.begin(),
                     dm.obs.begin() + static_cast<std::ptrdiff_t>(dm.length) * es.obs_dim);
      all_act.insert(all_act.end(), dm.actions.begin(), dm.actions.end());
    }
    policies::fit_min_max(all_obs, es.obs_dim, spec.obs_min, spec.obs_max);
    policies::fit_min_max(all_act, es.act_dim, spec.act_min, spec.act_max);
  }
  if (auto ok = policies::validate(spec); !ok) return ok.error();
  policies::DiffusionPolicy policy(spec);
  core::Rng init_rng(core::mix64(o.seed, 0x1417));
  policy.init(init_rng);
  for (auto& dm : demos) {  // the windows see normalised data; the policy normalises at act()
    policy.normalize_obs(dm.obs);
    policy.normalize_actions(dm.actions);
  }
  const auto chunks = make_windows(demos, o.recipe.windowing, es.obs_dim, es.act_dim, spec.obs_horizon,
                                   spec.pred_horizon, spec.action_horizon);
  const std::int64_t total = total_steps(o.recipe, chunks.n);
  log << policies::describe(spec) << ", " << policy.params().num_elements() << " parameters, " << chunks.n
      << " windows, " << total << " steps of batch " << o.recipe.batch_size << "\n";
  Trainer trainer(policy, o.recipe, core::mix64(o.seed, 0x7A1), total);
  policies::DiffusionPolicy eval_policy(spec);
  auto load_eval_weights = [&] {
    auto dst = eval_policy.params().values();
    if (const auto* ema = trainer.ema()) {
      const auto sh = ema->shadow();
      std::copy(sh.begin(), sh.end(), dst.begin());
    } else {
      eval_policy.params().copy_values_from(policy.params());
    }
    eval_policy.set_sampler(o.sampler, o.sampling_steps);
    eval_policy.set_bf16(o.bf16);
  };
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t per_epoch = std::max<std::int64_t>(trainer.steps_per_epoch(chunks), 1);
  if (o.records != nullptr)
    o.records->set_cadence(metrics_every(total, per_epoch, o.recipe.total_iters == 0), per_epoch);
  double epoch_sum = 0;
  std::int64_t epoch_n = 0;
  double best = -1;
  LoopState st;  // --resume: the loop's state at a snapshot (o.resume restores it, or leaves it fresh)
  if (o.resume != nullptr) {
    if (auto ok = o.resume->start(trainer, policy, st); !ok) return ok.error();
    epoch_sum = st.epoch_sum;
    epoch_n = st.epoch_n;
    best = st.best;
    result.final_loss = st.final_loss;
  }
  for (std::int64_t s = st.next; s < total; ++s) {
    const double loss = trainer.step(chunks);
    if (!std::isfinite(loss))
      return core::make_error(core::ErrorCode::numeric, "diffusion: non-finite loss at step " + std::to_string(s));
    epoch_sum += loss;
    ++epoch_n;
    result.final_loss = loss;
    if (o.records != nullptr) o.records->step(s + 1, loss);
    if (o.recipe.total_iters == 0 && epoch_n == per_epoch) {
      out << "epoch " << (s + 1) / per_epoch - 1 << " loss: " << fixed(epoch_sum / epoch_n, 6) << "\n";
      epoch_sum = 0;
      epoch_n = 0;
    } else if (o.recipe.total_iters > 0 && (s + 1) % 500 == 0) {
      log << "Iteration " << s + 1 << ", loss: " << python_repr(epoch_sum / epoch_n) << ", lr " << trainer.next_lr()
          << ", " << seconds_since(t0) << " s\n";
      epoch_sum = 0;
      epoch_n = 0;
    }
    if (o.recipe.eval_every > 0 && (s + 1) % o.recipe.eval_every == 0 && s + 1 < total) {
      load_eval_weights();
      const auto pe = evaluate(env, eval_policy, o.periodic_eval_episodes, core::mix64(o.seed, 0xE0 + s));
      log << "[eval @" << s + 1 << "] success_once: " << fixed(pe.success_rate, 4) << "\n";
      if (o.records != nullptr)
        if (auto ok = o.records->eval(s + 1, pe.success_rate, pe.avg_reward_all); !ok) return ok.error();
      if (pe.success_rate > best && !o.out_dir.empty()) {
        best = pe.success_rate;
        log << "New best success_rate: " << fixed(best, 4) << ". Saving checkpoint.\n";
        if (auto ok = save_run_policy(o.out_dir + "/best.ckpt", eval_policy, policy.params().values(), o); !ok)
          return ok.error();
      }
    }
    if (o.resume != nullptr) {
      st = {s + 1, epoch_sum, epoch_n, best, result.final_loss};
      if (auto ok = o.resume->after_step(trainer, policy, st, total); !ok) return ok.error();
    }
  }
  result.steps = trainer.steps();
  result.train_seconds = seconds_since(t0);
  log << "trained " << result.steps << " steps in " << result.train_seconds << " s\n";
  load_eval_weights();
  const auto t1 = std::chrono::steady_clock::now();
  result.eval = evaluate(env, eval_policy, o.eval_episodes, core::mix64(o.seed, 0xEEE), is_course_maze,
                         o.print_tests ? &out : nullptr);
  result.eval_seconds = seconds_since(t1);
  log << "evaluated " << o.eval_episodes << " episodes (" << result.eval.chunks << " chunks, "
      << result.eval.network_calls << " batched network calls) in " << result.eval_seconds << " s\n";
  if (!o.out_dir.empty())
    for (const auto& name : {std::string("final"), o.handout_checkpoint}) {
      if (name.empty()) continue;
      if (auto ok = save_run_policy(o.out_dir + "/" + name + ".ckpt", eval_policy, policy.params().values(), o); !ok)
        return ok.error();
    }
  print_summary(out, result.eval);
  (void)info;
  return result;
}

}  // namespace mimic::learners::diffusion
