// Shared body of every env_step/<env>/<n_envs> benchmark (include before any import).
//
// One iteration = one step of all n_envs envs on uniform random actions within the action box
// scaled by `action_scale` around its centre, with auto-reset (episode caps come from the env:
// Reacher 50 steps, InvertedPendulum termination or 1000), computing observation, reward and
// info every step. Items = env steps. Single thread; the loop allocates nothing (the actions
// buffer and EnvData are made before it).
#pragma once
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

namespace envbench {

template <class EnvT>
void run_env_step(benchmark::State& state, const EnvT& env, int n_envs, double action_scale) {
  auto data = env.make_data(n_envs);
  data.auto_reset = true;
  env.reset(data, 1);
  const auto& spec = env.spec();
  const int act_dim = spec.act_dim;
  std::vector<double> actions(static_cast<std::size_t>(n_envs) * act_dim);
  std::vector<double> mid(act_dim), half(act_dim);
  for (int j = 0; j < act_dim; ++j) {
    mid[j] = 0.5 * (spec.act_low[j] + spec.act_high[j]);
    half[j] = 0.5 * (spec.act_high[j] - spec.act_low[j]) * action_scale;
  }
  std::mt19937_64 gen(2);
  // 53 random bits to [-1, 1) directly (std::uniform_real_distribution calls logl per draw).
  const auto unit = [&gen] { return static_cast<double>(gen() >> 11) * 0x1p-52 - 1.0; };
  for (auto _ : state) {
    for (int i = 0; i < n_envs; ++i)
      for (int j = 0; j < act_dim; ++j) actions[i * act_dim + j] = mid[j] + half[j] * unit();
    env.step(data, actions);
    benchmark::DoNotOptimize(data.obs.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n_envs);
}

// "env_step/<env>/<n_envs>", the exact benchmark name the peers compare against.
inline std::string bench_name(const std::string& env, int n_envs) {
  return "env_step/" + env + "/" + std::to_string(n_envs);
}

}  // namespace envbench
