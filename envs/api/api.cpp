module;
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
module mimic.envs.api;
import mimic.core;

namespace mimic::envs {

EnvData Env::make_data(int n_envs) const {
  core::check(n_envs > 0, "make_data needs n_envs > 0");
  const EnvSpec& s = spec();
  const auto n = static_cast<std::size_t>(n_envs);
  EnvData d;
  d.n_envs = n_envs;
  d.qpos.assign(n * s.nq, 0.0);
  d.qvel.assign(n * s.nv, 0.0);
  d.aux.assign(n * s.aux_dim, 0.0);
  d.obs.assign(n * s.obs_dim, 0.0);
  d.final_obs.assign(n * s.obs_dim, 0.0);
  d.reward.assign(n, 0.0);
  d.reward_terms.assign(n * s.reward_terms.size(), 0.0);
  d.terminated.assign(n, 0);
  d.truncated.assign(n, 0);
  d.success.assign(n, 0);
  d.invalid.assign(n, 0);
  d.distance.assign(n, 0.0);
  d.elapsed.assign(n, 0);
  d.rng.assign(n, core::RngState{});
  d.workspace.work = make_workspace();
  d.workspace.owner = this;
  return d;
}

Workspace* Env::workspace(EnvData& data) const {
  if (data.workspace.owner != this) {
    data.workspace.work = make_workspace();
    data.workspace.owner = this;
  }
  return data.workspace.work.get();
}

namespace {

// Calls f(field of dst, field of src) for every per-env array of EnvData, in declaration order.
template <class Data, class Src, class F>
void for_each_array(Data& dst, Src& src, F&& f) {
  f(dst.qpos, src.qpos);
  f(dst.qvel, src.qvel);
  f(dst.aux, src.aux);
  f(dst.obs, src.obs);
  f(dst.final_obs, src.final_obs);
  f(dst.reward, src.reward);
  f(dst.reward_terms, src.reward_terms);
  f(dst.terminated, src.terminated);
  f(dst.truncated, src.truncated);
  f(dst.success, src.success);
  f(dst.invalid, src.invalid);
  f(dst.distance, src.distance);
  f(dst.elapsed, src.elapsed);
  f(dst.rng, src.rng);
}

}  // namespace

EnvData slice(const EnvData& data, int begin, int count) {
  core::check(count > 0 && begin >= 0 && begin + count <= data.n_envs, "slice: envs out of range");
  EnvData part;
  part.n_envs = count;
  part.auto_reset = data.auto_reset;
  for_each_array(part, data, [&](auto& out, const auto& in) {
    const std::size_t width = in.size() / static_cast<std::size_t>(data.n_envs);
    out.assign(in.begin() + static_cast<std::ptrdiff_t>(begin * width),
               in.begin() + static_cast<std::ptrdiff_t>((begin + count) * width));
  });
  return part;
}

void assign_slice(EnvData& data, int begin, const EnvData& part) {
  core::check(begin >= 0 && part.n_envs > 0 && begin + part.n_envs <= data.n_envs, "assign_slice: envs out of range");
  for_each_array(data, part, [&](auto& out, const auto& in) {
    const std::size_t width = out.size() / static_cast<std::size_t>(data.n_envs);
    core::check(in.size() == width * static_cast<std::size_t>(part.n_envs), "assign_slice: field sizes differ");
    std::copy(in.begin(), in.end(), out.begin() + static_cast<std::ptrdiff_t>(begin * width));
  });
}

void Env::reset(EnvData& data, std::uint64_t seed) const {
  const core::Rng root(seed);
  for (int i = 0; i < data.n_envs; ++i) {
    data.rng[i] = root.split(static_cast<std::uint64_t>(i)).state();
    reset_env(data, i);
  }
}

void Env::reset_env(EnvData& data, int i) const {
  core::check(i >= 0 && i < data.n_envs, "reset_env: env index out of range");
  data.elapsed[i] = 0;
  data.terminated[i] = 0;
  data.truncated[i] = 0;
  data.invalid[i] = 0;
  data.reward[i] = 0.0;
  const std::size_t n_terms = spec().reward_terms.size();
  for (std::size_t k = 0; k < n_terms; ++k) data.reward_terms[i * n_terms + k] = 0.0;
  core::Rng rng = core::Rng::from_state(data.rng[i]);
  reset_model(data, i, rng);
  data.rng[i] = rng.state();
}

std::span<const double> Env::obs(const EnvData& data, int i) const {
  const auto dim = static_cast<std::size_t>(spec().obs_dim);
  return std::span<const double>(data.obs).subspan(static_cast<std::size_t>(i) * dim, dim);
}

void random_actions(const EnvSpec& spec, core::Rng& rng, std::span<double> actions, double scale) {
  const auto dim = static_cast<std::size_t>(spec.act_dim);
  for (std::size_t k = 0; k < actions.size(); ++k) {
    const std::size_t j = k % dim;
    const double mid = 0.5 * (spec.act_low[j] + spec.act_high[j]);
    const double half = 0.5 * (spec.act_high[j] - spec.act_low[j]) * scale;
    actions[k] = mid + half * (2.0 * rng.uniform() - 1.0);
  }
}

bool flag_nonfinite_actions(const EnvSpec& spec, EnvData& data, std::span<const double> actions) {
  core::check(actions.size() == static_cast<std::size_t>(data.n_envs) * spec.act_dim,
              "step: actions must be (n_envs x act_dim)");
  bool all_finite = true;
  for (int i = 0; i < data.n_envs; ++i) {
    bool finite = true;
    for (int j = 0; j < spec.act_dim; ++j) finite = finite && std::isfinite(actions[i * spec.act_dim + j]);
    data.invalid[i] = finite ? 0 : 1;
    all_finite = all_finite && finite;
  }
  return all_finite;
}

void finish_step(const Env& env, EnvData& data) {
  const EnvSpec& s = env.spec();
  for (int i = 0; i < data.n_envs; ++i) {
    if (data.invalid[i]) {
      data.reward[i] = 0.0;
      data.terminated[i] = 1;
    }
    data.elapsed[i] += 1;
    data.truncated[i] = (s.max_steps > 0 && data.elapsed[i] >= s.max_steps) ? 1 : 0;
    if (data.auto_reset && (data.terminated[i] || data.truncated[i])) {
      for (int k = 0; k < s.obs_dim; ++k) data.final_obs[i * s.obs_dim + k] = data.obs[i * s.obs_dim + k];
      // Gymnasium's same-step autoreset: the step's results (reward, terms, flags, success,
      // distance) keep describing the step that ended the episode; only the state and obs
      // belong to the new one. reset_env clears them, so they are saved around it (a fixed
      // buffer: no allocation in the step loop).
      constexpr std::size_t kMaxTerms = 16;
      const std::size_t n_terms = s.reward_terms.size();
      core::check(n_terms <= kMaxTerms, "finish_step: at most 16 reward terms");
      double terms[kMaxTerms];
      for (std::size_t k = 0; k < n_terms; ++k) terms[k] = data.reward_terms[i * n_terms + k];
      const double reward = data.reward[i], distance = data.distance[i];
      const std::uint8_t terminated = data.terminated[i], truncated = data.truncated[i];
      const std::uint8_t invalid = data.invalid[i], success = data.success[i];
      env.reset_env(data, i);
      for (std::size_t k = 0; k < n_terms; ++k) data.reward_terms[i * n_terms + k] = terms[k];
      data.reward[i] = reward;
      data.distance[i] = distance;
      data.terminated[i] = terminated;
      data.truncated[i] = truncated;
      data.invalid[i] = invalid;
      data.success[i] = success;
    }
  }
}

}  // namespace mimic::envs
