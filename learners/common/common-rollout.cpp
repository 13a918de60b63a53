module;
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>
module mimic.learners.common;
import mimic.core;
import mimic.envs.api;
import mimic.policies;

namespace mimic::learners {

std::vector<Path> rollout(const envs::Env& env, policies::Policy* policy, envs::Expert* expert,
                          const RolloutOptions& o) {
  const auto& spec = env.spec();
  const int n = o.episodes;
  const int od = spec.obs_dim;
  const int ad = spec.act_dim;
  core::check(n > 0 && o.episode_length > 0, "rollout: need episodes > 0 and episode_length > 0");
  core::check(policy != nullptr || expert != nullptr, "rollout: need a policy or an expert");
  core::check(!(o.label || o.beta > 0) || expert != nullptr, "rollout: labels and beta mixing need an expert");
  if (policy) {
    core::check(policy->spec().obs_dim == od && policy->spec().act_dim == ad, "rollout: policy sizes differ from the env's");
  }

  envs::EnvData data = env.make_data(n);
  data.auto_reset = false;
  env.reset(data, o.env_seed);
  std::vector<core::Rng> policy_rng, beta_rng;
  for (int k = 0; k < n; ++k) {
    policy_rng.push_back(core::Rng(o.policy_seed).split(k));
    beta_rng.push_back(core::Rng(o.beta_seed).split(k));
  }
  const bool use_expert = expert != nullptr && (policy == nullptr || o.label || o.beta > 0);
  if (use_expert) {
    expert->prepare(n, o.expert_seed);
    for (int k = 0; k < n; ++k) expert->begin_episode(k, env.obs(data, k));
  }
  std::vector<std::uint8_t> episode_expert(n, 0);
  if (o.beta_per_episode) {
    for (int k = 0; k < n; ++k) episode_expert[k] = beta_rng[k].uniform() < o.beta;
  }

  std::vector<Path> paths(n);
  for (auto& p : paths) {
    p.obs.reserve(static_cast<std::size_t>(o.episode_length) * od);
    p.actions.reserve(static_cast<std::size_t>(o.episode_length) * ad);
    p.rewards.reserve(o.episode_length);
  }
  std::vector<int> active(n);
  for (int k = 0; k < n; ++k) active[k] = k;
  std::vector<double> step_actions(static_cast<std::size_t>(n) * ad, 0.0);
  std::vector<double> batch_obs, batch_act, label(ad);
  std::vector<core::Rng> batch_rng;

  for (int t = 0; t < o.episode_length && !active.empty(); ++t) {
    const int m = static_cast<int>(active.size());
    std::fill(step_actions.begin(), step_actions.end(), 0.0);
    if (policy) {
      // Gather the running episodes so the policy sees one dense batch.
      batch_obs.resize(static_cast<std::size_t>(m) * od);
      batch_act.resize(static_cast<std::size_t>(m) * ad);
      batch_rng.clear();
      for (int r = 0; r < m; ++r) {
        const auto ob = env.obs(data, active[r]);
        std::copy(ob.begin(), ob.end(), batch_obs.begin() + static_cast<std::ptrdiff_t>(r) * od);
        batch_rng.push_back(policy_rng[active[r]]);
      }
      policy->act(batch_obs, m, batch_act, o.mode, batch_rng);
      for (int r = 0; r < m; ++r) {
        policy_rng[active[r]] = batch_rng[r];
        std::copy_n(batch_act.begin() + static_cast<std::ptrdiff_t>(r) * ad, ad,
                    step_actions.begin() + static_cast<std::ptrdiff_t>(active[r]) * ad);
      }
    }
    for (int r = 0; r < m; ++r) {
      const int k = active[r];
      auto& p = paths[k];
      const auto ob = env.obs(data, k);
      p.obs.insert(p.obs.end(), ob.begin(), ob.end());
      double* act = step_actions.data() + static_cast<std::size_t>(k) * ad;
      if (use_expert) {
        if (o.fresh_labels && t > 0) expert->begin_episode(k, ob);
        expert->act(k, ob, label);
        if (o.label || policy == nullptr) p.labels.insert(p.labels.end(), label.begin(), label.end());
        bool take_expert = policy == nullptr;
        if (!take_expert && o.beta > 0) {
          take_expert = o.beta_per_episode ? episode_expert[k] != 0 : beta_rng[k].uniform() < o.beta;
        }
        if (take_expert) std::copy(label.begin(), label.end(), act);
      }
      p.actions.insert(p.actions.end(), act, act + ad);
    }
    env.step(data, step_actions);
    std::vector<int> still;
    still.reserve(m);
    for (int k : active) {
      auto& p = paths[k];
      p.rewards.push_back(data.reward[k]);
      p.total_reward += data.reward[k];
      ++p.length;
      const bool done = data.terminated[k] || data.truncated[k] || p.length >= o.episode_length;
      if (done) {
        p.terminated = data.terminated[k] != 0;
        p.success = data.success[k] != 0;
      } else {
        still.push_back(k);
      }
    }
    active.swap(still);
  }
  // Demonstrations store the expert's executed actions as their labels' twin; keep one copy.
  if (policy == nullptr) {
    for (auto& p : paths) p.labels.clear();
  }
  return paths;
}

}  // namespace mimic::learners
