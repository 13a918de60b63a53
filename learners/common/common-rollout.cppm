module;
#include <cstdint>
#include <vector>
export module mimic.learners.common:rollout;
import mimic.core;
import mimic.envs.api;
import mimic.policies;
import :data;

export namespace mimic::learners {

/// How to run a batch of episodes. Episode k runs in env slot k of one batched EnvData: its reset
/// draws come from Rng(env_seed).split(k) (Env::reset), its action noise from Rng(policy_seed).split(k)
/// and its β draws from Rng(beta_seed).split(k), so an episode depends on its own streams only.
struct RolloutOptions {
  int episodes = 1;
  int episode_length = 0;  // step cap (> 0); the env's own termination/truncation also ends an episode
  std::uint64_t env_seed = 0;
  std::uint64_t policy_seed = 0;
  std::uint64_t expert_seed = 0;  // Expert::prepare
  std::uint64_t beta_seed = 0;
  policies::ActMode mode = policies::ActMode::sample;
  double beta = 0.0;               // probability that the expert's action is executed (needs an expert)
  bool beta_per_episode = false;   // one β draw per episode instead of per step
  bool label = false;              // store the expert's action at every visited state (needs an expert)
  bool fresh_labels = false;       // label each state with a freshly started expert (begin_episode at that
                                   // state): a stateful tracker's label then depends on the state alone
  bool expert_carry_over = false;  // the course's never-reset controller: one expert slot labels every
                                   // episode in order, begin_episode only before the first (episodes then
                                   // run one at a time; episode k keeps the start of slot k)
};

/// Runs `options.episodes` episodes. With a policy, it acts (and the expert labels / mixes in when
/// asked); with policy == nullptr the expert acts alone (demonstrations). Every expert slot starts
/// its episode with begin_episode, so stateful experts (waypoint controllers) reset per path and
/// label every visited state exactly once, in order; with expert_carry_over one slot's state runs on
/// through all episodes instead.
std::vector<Path> rollout(const envs::Env& env, policies::Policy* policy, envs::Expert* expert,
                          const RolloutOptions& options);

}  // namespace mimic::learners
