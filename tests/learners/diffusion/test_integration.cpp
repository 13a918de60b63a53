#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "../../modules/policies/diffusion_fixture.h"
import mimic.core;
import mimic.checkpoint;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.diffusion;
import mimic.learners.cli;

// The diffusion policy as a first-class Policy: the shared evaluation (learners.common rollout,
// which `mimic eval` runs) drives a loaded diffusion checkpoint exactly like the diffusion
// learner's own batched evaluation, and so does the --video recorder; `mimic eval`'s sampler flags
// are checked.
using namespace mimic;
namespace ld = mimic::learners::diffusion;
namespace L = mimic::learners;

namespace {

std::unique_ptr<policies::DiffusionPolicy> small_policy(const envs::EnvSpec& es, std::uint64_t seed) {
  auto p = std::make_unique<policies::DiffusionPolicy>(diffusion_fixture::tiny_spec(es.obs_dim, es.act_dim));
  core::Rng rng(seed);
  p->init(rng);
  return p;
}

// The pendulum, whose episodes end at different steps, so a rollout must keep each episode in its
// row (a stateful policy sees a fixed batch with a mask, not a compacted one); a small diffusion
// policy, and the same one loaded back from its checkpoint behind Policy, both sampling DDIM-2.
struct Pendulum {
  std::unique_ptr<envs::Env> env;
  std::unique_ptr<policies::DiffusionPolicy> own;
  std::unique_ptr<policies::Policy> loaded;
};

Pendulum pendulum() {
  Pendulum c;
  auto env = envs::registry::make_env("inverted-pendulum-v4");
  EXPECT_TRUE(env);
  if (!env) return c;
  c.env = std::move(*env);
  c.own = small_policy(c.env->spec(), 3);
  auto loaded = policies::from_checkpoint(policies::diffusion_to_checkpoint(*c.own));
  EXPECT_TRUE(loaded) << loaded.error().describe();
  if (!loaded) return c;
  c.loaded = std::move(*loaded);
  static_cast<policies::DiffusionActor&>(*c.loaded).diffusion().set_sampler(policies::SamplerKind::ddim, 2);
  c.own->set_sampler(policies::SamplerKind::ddim, 2);
  return c;
}

}  // namespace

TEST(DiffusionIntegration, SharedEvaluationEqualsTheDiffusionLearnersOwn) {
  auto c = pendulum();
  ASSERT_TRUE(c.loaded);
  const auto& es = c.env->spec();
  const std::uint64_t run_seed = 4;
  const auto streams = ld::final_eval_streams(run_seed);
  const int episodes = 7;
  // What a diffusion run prints at its end (run(): evaluate(..., mix64(seed, 0xEEE))) ...
  const auto own = ld::evaluate(*c.env, *c.own, episodes, streams.env_seed);
  // ... and what `mimic eval --checkpoint final.ckpt --seed 4` computes through Policy.
  L::EvalProtocol p;
  p.episodes = episodes;
  p.episode_length = es.max_steps > 0 ? es.max_steps : 1000;
  p.env_seed = streams.env_seed;
  p.policy_seed = streams.policy_seed;
  const auto shared = L::evaluate(*c.env, *c.loaded, p);
  ASSERT_EQ(shared.episodes, episodes);
  EXPECT_NE(*std::min_element(shared.lengths.begin(), shared.lengths.end()),
            *std::max_element(shared.lengths.begin(), shared.lengths.end()));
  EXPECT_EQ(shared.returns, own.returns);  // bitwise: the same observations, noise and actions
  EXPECT_EQ(shared.success, own.success);
  EXPECT_EQ(L::summary_lines(shared).substr(0, 14), "Success rate: ");
  // Evaluating twice gives the same result (begin_episodes resets every row's history).
  const auto again = L::evaluate(*c.env, *c.loaded, p);
  EXPECT_EQ(again.returns, shared.returns);
  // Deterministic mode: a function of the observations only, so two runs agree too.
  p.deterministic = true;
  const auto d1 = L::evaluate(*c.env, *c.loaded, p);
  p.policy_seed += 1;
  const auto d2 = L::evaluate(*c.env, *c.loaded, p);
  EXPECT_EQ(d1.returns, d2.returns);
}

TEST(DiffusionIntegration, FilmedEpisodesAreTheEvaluationsOwn) {
  // `--video` of a diffusion run films through mimic.learners.cli's recorder: its episodes are the
  // final evaluation's, row for row, even as episodes of different lengths finish.
  if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg not on PATH";
  auto c = pendulum();
  ASSERT_TRUE(c.loaded);
  auto info = envs::registry::env_info("inverted-pendulum-v4");
  ASSERT_TRUE(info);
  const auto streams = ld::final_eval_streams(9);
  const auto own = ld::evaluate(*c.env, *c.own, 6, streams.env_seed);
  const auto dir = std::filesystem::temp_directory_path() / ("mimic-diffusion-films-" + std::to_string(::getpid()));
  mimic::learners::cli::VideoOptions vo;
  vo.episodes = 6;
  vo.record = 6;
  vo.episode_length = c.env->spec().max_steps;
  vo.env_seed = streams.env_seed;
  vo.policy_seed = streams.policy_seed;
  vo.size = 64;  // the smallest frames: the test is about which episodes, not how they look
  vo.dir = dir.string();
  auto films = mimic::learners::cli::record_eval_videos(*c.env, *info, *c.loaded, vo);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  ASSERT_TRUE(films) << films.error().describe();
  ASSERT_EQ(films->size(), 6u);
  std::vector<int> lengths;
  for (std::size_t k = 0; k < films->size(); ++k) {
    const auto& f = (*films)[k];
    lengths.push_back(f.length);
    EXPECT_EQ(f.frames, f.length + 1);
    EXPECT_EQ(f.episode_return, own.returns[k]) << "episode " << k;  // bitwise: the same actions
    EXPECT_EQ(f.success, own.success[k] != 0) << "episode " << k;
  }
  EXPECT_NE(*std::min_element(lengths.begin(), lengths.end()), *std::max_element(lengths.begin(), lengths.end()));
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
