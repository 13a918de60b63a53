// Setup shared by the learner tests (tests/learners/{common,bc,dagger,reinforce}; include
// "../common/learner_fixture.h", which brings fake_env.h): small initialised policies, the 571 REINFORCE policy and
// baseline pair, expert-demonstration rollout options and reading back the handout lines a loop
// printed into a tmpfile.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>

// fake_env.h too, so that a test including this header has every #include before the first import.
#include "fake_env.h"
import mimic.core;
import mimic.policies;
import mimic.learners.common;

namespace fixture {

// A policy of `kind` for the 2-D fake point (obs 2, act 2, 32 hidden units, the default 2 hidden
// layers), initialised from Rng(seed).
inline std::unique_ptr<mimic::policies::Policy> point_policy(mimic::policies::PolicyKind kind, std::uint64_t seed) {
  mimic::policies::PolicySpec s;
  s.kind = kind;
  s.obs_dim = 2;
  s.act_dim = 2;
  s.hidden_dim = 32;
  auto p = std::move(mimic::policies::make_policy(s).value());
  mimic::core::Rng rng(seed);
  p->init(rng);
  return p;
}

// The 571 REINFORCE pair: RLPolicy (Gaussian, σ = exp(log σ) with no clamp and no eps) and
// RLBaseline (an MLP of the same width with one output).
struct RlPair {
  std::unique_ptr<mimic::policies::Policy> policy, baseline;
};

// The pair for obs_dim -> act_dim with `hidden_dim` units, initialised from Rng(policy_seed) and
// Rng(baseline_seed).
inline RlPair rl_pair(int obs_dim, int act_dim, int hidden_dim, std::uint64_t policy_seed,
                      std::uint64_t baseline_seed) {
  mimic::policies::PolicySpec s;
  s.kind = mimic::policies::PolicyKind::gaussian;
  s.obs_dim = obs_dim;
  s.act_dim = act_dim;
  s.hidden_dim = hidden_dim;
  s.gaussian.clamp_log_std = false;
  s.gaussian.std_eps = 0.0f;
  mimic::policies::PolicySpec bs = s;
  bs.kind = mimic::policies::PolicyKind::mlp;
  bs.act_dim = 1;
  RlPair r{std::move(mimic::policies::make_policy(s).value()), std::move(mimic::policies::make_policy(bs).value())};
  mimic::core::Rng r1(policy_seed), r2(baseline_seed);
  r.policy->init(r1);
  r.baseline->init(r2);
  return r;
}

// Rollout options of `episodes` expert demonstrations capped at `episode_length` steps, reset
// from `env_seed` (the other fields keep their defaults).
inline mimic::learners::RolloutOptions demo_options(int episodes, int episode_length, std::uint64_t env_seed) {
  mimic::learners::RolloutOptions o;
  o.episodes = episodes;
  o.episode_length = episode_length;
  o.env_seed = env_seed;
  return o;
}

// Everything written to `f` so far (it is rewound first).
inline std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, f)) s.append(buf, n);
  return s;
}

}  // namespace fixture
