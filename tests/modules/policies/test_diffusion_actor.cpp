#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "diffusion_fixture.h"
import mimic.core;
import mimic.checkpoint;
import mimic.policies;

// The diffusion policy on the shared Policy interface (DiffusionActor) and its checkpoint: what
// eval, render, serve and embedding code rely on when they load any checkpoint with
// from_checkpoint and drive it through Policy.
using namespace mimic;

namespace {

policies::DiffusionSpec small_spec() {
  policies::DiffusionSpec s = diffusion_fixture::tiny_spec(3, 2);
  s.action_horizon = 3;
  s.obs_min = {-1, -2, -3};
  s.obs_max = {1, 2, 3};
  s.act_min = {-0.5f, -1};
  s.act_max = {0.5f, 1};
  return s;
}

std::unique_ptr<policies::DiffusionPolicy> trained_like(std::uint64_t seed) {
  auto p = std::make_unique<policies::DiffusionPolicy>(small_spec());
  core::Rng rng(seed);
  p->init(rng);
  p->set_sampler(policies::SamplerKind::ddim, 3);
  return p;
}

std::vector<double> obs_at(int t, int n) {
  std::vector<double> o(static_cast<std::size_t>(n) * 3);
  for (std::size_t i = 0; i < o.size(); ++i) o[i] = 0.1 * static_cast<double>((i * 7 + t * 3) % 11) - 0.5;
  return o;
}

std::vector<core::Rng> streams(int n, std::uint64_t seed) {
  std::vector<core::Rng> r;
  for (int i = 0; i < n; ++i) r.push_back(core::Rng(seed).split(static_cast<std::uint64_t>(i)));
  return r;
}

bool same(const core::RngState& a, const core::RngState& b) {
  return a.seed == b.seed && a.stream == b.stream && a.counter == b.counter && a.used == b.used &&
         a.has_spare == b.has_spare;
}

}  // namespace

TEST(DiffusionActor, CheckpointRoundTripComesBackAsAnActor) {
  auto dp = trained_like(5);
  const auto ck = policies::diffusion_to_checkpoint(*dp, {}, {{"env", "reacher-v4"}});
  EXPECT_TRUE(policies::is_diffusion_checkpoint(ck));
  EXPECT_EQ(ck.metadata.at("env"), "reacher-v4");
  EXPECT_EQ(ck.metadata.at("algo"), "diffusion");
  auto loaded = policies::from_checkpoint(ck);
  ASSERT_TRUE(loaded) << loaded.error().describe();
  policies::Policy& p = **loaded;
  EXPECT_EQ(p.spec().kind, policies::PolicyKind::diffusion);
  EXPECT_EQ(p.spec().obs_dim, 3);
  EXPECT_EQ(p.spec().act_dim, 2);
  EXPECT_TRUE(p.stateful());
  // params() is the U-Net's slab, bit for bit.
  EXPECT_EQ(p.params().hash(), dp->params().hash());
  auto& actor = static_cast<policies::DiffusionActor&>(p);
  EXPECT_EQ(actor.diffusion().spec().obs_min, small_spec().obs_min);
  EXPECT_EQ(actor.diffusion().spec().action_horizon, 3);
  // to_checkpoint on the Policy writes the diffusion format again.
  const auto again = policies::to_checkpoint(p);
  EXPECT_TRUE(policies::is_diffusion_checkpoint(again));
  ASSERT_EQ(again.parameters.size(), ck.parameters.size());
  EXPECT_EQ(again.architecture, ck.architecture);
  // A Gaussian checkpoint is not a diffusion one.
  policies::PolicySpec g;
  g.obs_dim = 3;
  g.act_dim = 2;
  auto gp = policies::make_policy(g);
  ASSERT_TRUE(gp);
  EXPECT_FALSE(policies::is_diffusion_checkpoint(policies::to_checkpoint(**gp)));
}

TEST(DiffusionActor, CorruptCheckpointsNameTheEntry) {
  auto dp = trained_like(6);
  auto ck = policies::diffusion_to_checkpoint(*dp);
  auto missing = ck;
  missing.parameters.erase(missing.parameters.begin() + 3);
  auto r = policies::from_checkpoint(missing);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().describe().find(ck.parameters[3].name), std::string::npos) << r.error().describe();
  auto bad_arch = ck;
  bad_arch.architecture = R"({"kind": "diffusion", "obs_dim": 3})";
  r = policies::from_checkpoint(bad_arch);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().describe().find("act_dim"), std::string::npos) << r.error().describe();
  auto bad_stats = ck;
  bad_stats.normalization[0] = checkpoint::NamedTensor::from_f32("state.min", {2}, std::vector<float>{0, 0});
  r = policies::from_checkpoint(bad_stats);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().describe().find("state.min"), std::string::npos) << r.error().describe();
}

TEST(DiffusionActor, ActsExactlyLikeTheDiffusionPolicy) {
  // Sample mode through Policy::act equals DiffusionPolicy::act with the same streams, step by
  // step across re-plans (action_horizon 3, so steps 0, 3, 6 sample new chunks).
  const int n = 4;
  policies::DiffusionActor actor(trained_like(7));
  auto ref = trained_like(7);
  auto ra = streams(n, 11), rb = streams(n, 11);
  std::vector<double> a(n * 2), b(n * 2);
  for (int t = 0; t < 8; ++t) {
    const auto o = obs_at(t, n);
    actor.act(o, n, a, policies::ActMode::sample, ra);
    ref->act(o, n, b, rb);
    EXPECT_EQ(a, b) << "step " << t;
  }
  EXPECT_EQ(actor.diffusion().chunks_sampled(), 3 * n);
  EXPECT_EQ(actor.diffusion().network_calls(), 3 * 3);  // one call per DDIM step per re-plan, batched
}

TEST(DiffusionActor, BeginEpisodesForgetsOnlyThoseRows) {
  const int n = 3;
  policies::DiffusionActor actor(trained_like(8));
  auto r = streams(n, 12);
  std::vector<double> act(n * 2);
  for (int t = 0; t < 2; ++t) actor.act(obs_at(t, n), n, act, policies::ActMode::sample, r);
  // Row 1 starts a new episode: its history is refilled from the next observation and it
  // re-plans at once; rows 0 and 2 continue their chunks (no re-plan at step 2 of 3).
  const int row = 1;
  actor.begin_episodes(n, std::span<const int>(&row, 1));
  const auto before = actor.diffusion().chunks_sampled();
  actor.act(obs_at(2, n), n, act, policies::ActMode::sample, r);
  EXPECT_EQ(actor.diffusion().chunks_sampled(), before + 1);
  const auto o = obs_at(2, n);
  const auto stack = actor.diffusion().queue().stack(1);
  std::vector<float> want(o.begin() + 3, o.begin() + 6);
  actor.diffusion().normalize_obs(want);
  for (int s = 0; s < 2; ++s)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(stack[s * 3 + k], want[k]);
}

TEST(DiffusionActor, DeterministicModeIgnoresRngsAndRepeatsPerEpisode) {
  const int n = 2;
  policies::DiffusionActor actor(trained_like(9));
  std::vector<core::Rng> none;
  std::vector<std::vector<double>> first, second;
  for (int episode = 0; episode < 2; ++episode) {
    const std::vector<int> rows = {0, 1};
    actor.begin_episodes(n, rows);
    for (int t = 0; t < 5; ++t) {
      std::vector<double> act(n * 2);
      actor.act(obs_at(t, n), n, act, policies::ActMode::deterministic, none);
      (episode == 0 ? first : second).push_back(act);
    }
  }
  EXPECT_EQ(first, second);  // the same observations give the same episode
  // A sampled episode differs from the deterministic one (the noise really is a stream).
  auto r = streams(n, 99);
  actor.begin_episodes(n, std::vector<int>{0, 1});
  std::vector<double> act(n * 2);
  actor.act(obs_at(0, n), n, act, policies::ActMode::sample, r);
  EXPECT_NE(act, first[0]);
}

TEST(DiffusionActor, InactiveRowsKeepTheirStateAndStreams) {
  const int n = 3;
  policies::DiffusionActor actor(trained_like(10));
  auto r = streams(n, 13);
  std::vector<double> act(n * 2, 7.0);
  const std::vector<std::uint8_t> active = {1, 0, 1};
  const core::RngState r1 = r[1].state();
  actor.act_active(obs_at(0, n), n, act, policies::ActMode::sample, r, active);
  EXPECT_EQ(act[2], 0.0);
  EXPECT_EQ(act[3], 0.0);
  EXPECT_TRUE(same(r[1].state(), r1));
  EXPECT_FALSE(same(r[0].state(), core::Rng(13).split(0).state()));  // active rows drew noise
  EXPECT_EQ(actor.diffusion().queue().size(1), 0);                   // nothing queued for row 1
}

TEST(DiffusionActor, IsNeverMadeByMakePolicy) {
  policies::PolicySpec s;
  s.kind = policies::PolicyKind::diffusion;
  s.obs_dim = 3;
  s.act_dim = 2;
  auto p = policies::make_policy(s);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().describe().find("--algo diffusion"), std::string::npos) << p.error().describe();
  EXPECT_EQ(policies::kind_name(policies::PolicyKind::diffusion), "diffusion");
}

TEST(DiffusionActorDeath, HasNoDensityAndNoPairLoss) {
  policies::DiffusionActor actor(trained_like(11));
  std::vector<float> o(3), a(2), out(1);
  EXPECT_DEATH(actor.log_prob(o, a, 1, out), "no tractable log-density");
  EXPECT_DEATH((void)actor.loss_backward(o, a, 1, {}), "mimic.learners.diffusion");
}
