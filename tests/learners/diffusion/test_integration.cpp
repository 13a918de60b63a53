#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>
import mimic.core;
import mimic.checkpoint;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.diffusion;

// The diffusion policy as a first-class Policy: the shared evaluation (learners.common rollout,
// which `mimic eval` runs) drives a loaded diffusion checkpoint exactly like the diffusion
// learner's own batched evaluation, and `mimic eval`'s sampler flags are checked.
using namespace mimic;
namespace ld = mimic::learners::diffusion;
namespace L = mimic::learners;

namespace {

std::unique_ptr<policies::DiffusionPolicy> small_policy(const envs::EnvSpec& es, std::uint64_t seed) {
  policies::DiffusionSpec s;
  s.obs_dim = es.obs_dim;
  s.act_dim = es.act_dim;
  s.obs_horizon = 2;
  s.pred_horizon = 8;
  s.action_horizon = 4;
  s.embed_dim = 8;
  s.down_dims = {8, 16};
  s.groups = 4;
  auto p = std::make_unique<policies::DiffusionPolicy>(s);
  core::Rng rng(seed);
  p->init(rng);
  return p;
}

}  // namespace

TEST(DiffusionIntegration, SharedEvaluationEqualsTheDiffusionLearnersOwn) {
  // The pendulum's episodes end at different steps, so the shared rollout must keep each
  // episode in its row (a stateful policy sees a fixed batch with a mask, not a compacted one).
  auto env = envs::registry::make_env("inverted-pendulum-v4");
  ASSERT_TRUE(env);
  const auto& es = (*env)->spec();
  auto dp = small_policy(es, 3);
  const auto ck = policies::diffusion_to_checkpoint(*dp);
  auto loaded = policies::from_checkpoint(ck);
  ASSERT_TRUE(loaded) << loaded.error().describe();
  auto& actor = static_cast<policies::DiffusionActor&>(**loaded);
  actor.diffusion().set_sampler(policies::SamplerKind::ddim, 2);
  dp->set_sampler(policies::SamplerKind::ddim, 2);

  const std::uint64_t run_seed = 4;
  const auto streams = ld::final_eval_streams(run_seed);
  const int episodes = 7;
  // What a diffusion run prints at its end (run(): evaluate(..., mix64(seed, 0xEEE))) ...
  const auto own = ld::evaluate(**env, *dp, episodes, streams.env_seed);
  // ... and what `mimic eval --checkpoint final.ckpt --seed 4` computes through Policy.
  L::EvalProtocol p;
  p.episodes = episodes;
  p.episode_length = es.max_steps > 0 ? es.max_steps : 1000;
  p.env_seed = streams.env_seed;
  p.policy_seed = streams.policy_seed;
  const auto shared = L::evaluate(**env, **loaded, p);
  ASSERT_EQ(shared.episodes, episodes);
  EXPECT_NE(*std::min_element(shared.lengths.begin(), shared.lengths.end()),
            *std::max_element(shared.lengths.begin(), shared.lengths.end()));
  EXPECT_EQ(shared.returns, own.returns);  // bitwise: the same observations, noise and actions
  EXPECT_EQ(shared.success, own.success);
  EXPECT_EQ(L::summary_lines(shared).substr(0, 14), "Success rate: ");
  // Evaluating twice gives the same result (begin_episodes resets every row's history).
  const auto again = L::evaluate(**env, **loaded, p);
  EXPECT_EQ(again.returns, shared.returns);
  // Deterministic mode: a function of the observations only, so two runs agree too.
  p.deterministic = true;
  const auto d1 = L::evaluate(**env, **loaded, p);
  p.policy_seed += 1;
  const auto d2 = L::evaluate(**env, **loaded, p);
  EXPECT_EQ(d1.returns, d2.returns);
}

TEST(DiffusionIntegration, SamplingFlagsFallBackToTheRunsChoice) {
  auto env = envs::registry::make_env("reacher-v4");
  ASSERT_TRUE(env);
  auto dp = small_policy((*env)->spec(), 5);
  ld::RunOptions o;
  o.env = "reacher-v4";
  o.sampler = policies::SamplerKind::ddim;
  o.sampling_steps = 7;
  const auto ck = policies::diffusion_to_checkpoint(*dp, {}, ld::checkpoint_metadata(o));
  EXPECT_EQ(ck.metadata.at("env"), "reacher-v4");
  EXPECT_EQ(ck.metadata.at("episode_length"), std::to_string((*env)->spec().max_steps));
  ASSERT_TRUE(ld::configure_sampling(*dp, ck, {}));
  EXPECT_EQ(dp->plan().timesteps.size(), 7u);  // the run's DDIM-7
  ASSERT_TRUE(ld::configure_sampling(*dp, ck, {"ddpm", 0, false}));
  EXPECT_EQ(dp->plan().timesteps.size(), 100u);
  ASSERT_TRUE(ld::configure_sampling(*dp, ck, {"ddim", 3, false}));
  EXPECT_EQ(dp->plan().timesteps.size(), 3u);
  auto bad = ld::configure_sampling(*dp, ck, {"euler", 0, false});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().describe().find("euler"), std::string::npos);
  bad = ld::configure_sampling(*dp, ck, {"ddim", 101, false});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().describe().find("1..100"), std::string::npos) << bad.error().describe();
}
