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
namespace {

// What the episodes of one rollout() call share: the actors, the options and each episode's streams.
struct Episodes {
  const envs::Env& env;
  policies::Policy* policy;
  envs::Expert* expert;
  const RolloutOptions& o;
  bool use_expert;
  std::vector<core::Rng> policy_rng, beta_rng;  // (episodes)
  std::vector<std::uint8_t> episode_expert;     // (episodes) beta_per_episode draws
  std::vector<Path> paths;                      // (episodes)
};

// Runs episodes first .. first + data.n_envs − 1 to the end in env slots 0 .. n_envs − 1 of `data`
// (already reset). Episode k is labelled by expert slot `shared_slot` if >= 0, else by slot k.
void run(Episodes& e, envs::EnvData& data, int first, int shared_slot) {
  const auto& o = e.o;
  const int od = e.env.spec().obs_dim;
  const int ad = e.env.spec().act_dim;
  const int n = data.n_envs;
  std::vector<int> active(n);
  for (int s = 0; s < n; ++s) active[s] = s;
  std::vector<double> step_actions(static_cast<std::size_t>(n) * ad, 0.0);
  std::vector<double> batch_obs, batch_act, label(ad);
  std::vector<core::Rng> batch_rng;
  // A stateful policy (the diffusion policy's observation history and action chunk) keeps slot s =
  // episode first + s for the whole run: it sees all n slots with a mask, never a compacted batch.
  const bool stateful = e.policy != nullptr && e.policy->stateful();
  std::vector<std::uint8_t> live(stateful ? n : 0, 1);
  if (stateful) e.policy->begin_episodes(n, active);

  for (int t = 0; t < o.episode_length && !active.empty(); ++t) {
    const int m = static_cast<int>(active.size());
    std::fill(step_actions.begin(), step_actions.end(), 0.0);
    if (stateful) {
      std::fill(live.begin(), live.end(), 0);
      for (int s : active) live[s] = 1;
      e.policy->act_active(data.obs, n, step_actions, o.mode, std::span(e.policy_rng).subspan(first, n), live);
    } else if (e.policy) {
      // Gather the running episodes so the policy sees one dense batch.
      batch_obs.resize(static_cast<std::size_t>(m) * od);
      batch_act.resize(static_cast<std::size_t>(m) * ad);
      batch_rng.clear();
      for (int r = 0; r < m; ++r) {
        const auto ob = e.env.obs(data, active[r]);
        std::copy(ob.begin(), ob.end(), batch_obs.begin() + static_cast<std::ptrdiff_t>(r) * od);
        batch_rng.push_back(e.policy_rng[first + active[r]]);
      }
      e.policy->act(batch_obs, m, batch_act, o.mode, batch_rng);
      for (int r = 0; r < m; ++r) {
        e.policy_rng[first + active[r]] = batch_rng[r];
        std::copy_n(batch_act.begin() + static_cast<std::ptrdiff_t>(r) * ad, ad,
                    step_actions.begin() + static_cast<std::ptrdiff_t>(active[r]) * ad);
      }
    }
    for (int r = 0; r < m; ++r) {
      const int s = active[r];
      const int k = first + s;
      const int slot = shared_slot >= 0 ? shared_slot : k;
      auto& p = e.paths[k];
      const auto ob = e.env.obs(data, s);
      p.obs.insert(p.obs.end(), ob.begin(), ob.end());
      double* act = step_actions.data() + static_cast<std::size_t>(s) * ad;
      if (e.use_expert) {
        if (o.fresh_labels && t > 0) e.expert->begin_episode(slot, ob);
        e.expert->act(slot, ob, label);
        if (o.label || e.policy == nullptr) p.labels.insert(p.labels.end(), label.begin(), label.end());
        bool take_expert = e.policy == nullptr;
        if (!take_expert && o.beta > 0) {
          take_expert = o.beta_per_episode ? e.episode_expert[k] != 0 : e.beta_rng[k].uniform() < o.beta;
        }
        if (take_expert) std::copy(label.begin(), label.end(), act);
      }
      p.actions.insert(p.actions.end(), act, act + ad);
    }
    e.env.step(data, step_actions);
    std::vector<int> still;
    still.reserve(m);
    for (int s : active) {
      auto& p = e.paths[first + s];
      p.rewards.push_back(data.reward[s]);
      p.total_reward += data.reward[s];
      ++p.length;
      const bool done = data.terminated[s] || data.truncated[s] || p.length >= o.episode_length;
      if (done) {
        p.terminated = data.terminated[s] != 0;
        p.success = data.success[s] != 0;
      } else {
        still.push_back(s);
      }
    }
    active.swap(still);
  }
}

}  // namespace

std::vector<Path> rollout(const envs::Env& env, policies::Policy* policy, envs::Expert* expert,
                          const RolloutOptions& o) {
  const auto& spec = env.spec();
  const int n = o.episodes;
  const int ad = spec.act_dim;
  core::check(n > 0 && o.episode_length > 0, "rollout: need episodes > 0 and episode_length > 0");
  core::check(policy != nullptr || expert != nullptr, "rollout: need a policy or an expert");
  core::check(!(o.label || o.beta > 0) || expert != nullptr, "rollout: labels and beta mixing need an expert");
  core::check(!(o.expert_carry_over && o.fresh_labels),
              "rollout: expert_carry_over and fresh_labels exclude each other");
  if (policy) {
    core::check(policy->spec().obs_dim == spec.obs_dim && policy->spec().act_dim == ad,
                "rollout: policy sizes differ from the env's");
  }

  Episodes e{env, policy, expert, o, expert != nullptr && (policy == nullptr || o.label || o.beta > 0), {}, {}, {}, {}};
  for (int k = 0; k < n; ++k) {
    e.policy_rng.push_back(core::Rng(o.policy_seed).split(k));
    e.beta_rng.push_back(core::Rng(o.beta_seed).split(k));
  }
  e.episode_expert.assign(n, 0);
  if (o.beta_per_episode) {
    for (int k = 0; k < n; ++k) e.episode_expert[k] = e.beta_rng[k].uniform() < o.beta;
  }
  e.paths.resize(n);
  for (auto& p : e.paths) {
    p.obs.reserve(static_cast<std::size_t>(o.episode_length) * spec.obs_dim);
    p.actions.reserve(static_cast<std::size_t>(o.episode_length) * ad);
    p.rewards.reserve(o.episode_length);
  }

  if (e.use_expert && o.expert_carry_over) {
    // The course's never-reset controller: one expert slot, episodes in order, begin_episode only
    // before the first. Each episode runs alone in a one-env batch whose reset stream is set to
    // Rng(env_seed).split(k), so episode k starts where it would in the batched run.
    envs::EnvData data = env.make_data(1);
    data.auto_reset = false;
    env.reset(data, o.env_seed);
    expert->prepare(1, o.expert_seed);
    for (int k = 0; k < n; ++k) {
      data.rng[0] = core::Rng(o.env_seed).split(static_cast<std::uint64_t>(k)).state();
      env.reset_env(data, 0);
      if (k == 0) expert->begin_episode(0, env.obs(data, 0));
      run(e, data, k, 0);
    }
  } else {
    envs::EnvData data = env.make_data(n);
    data.auto_reset = false;
    env.reset(data, o.env_seed);
    if (e.use_expert) {
      expert->prepare(n, o.expert_seed);
      for (int k = 0; k < n; ++k) expert->begin_episode(k, env.obs(data, k));
    }
    run(e, data, 0, -1);
  }
  // Demonstrations store the expert's executed actions as their labels' twin; keep one copy.
  if (policy == nullptr) {
    for (auto& p : e.paths) p.labels.clear();
  }
  return std::move(e.paths);
}

}  // namespace mimic::learners
