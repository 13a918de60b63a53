// Diagnostic (DISABLED_): dumps one REINFORCE iteration on inverted-pendulum-v4 for a PyTorch replay.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "../common/learner_fixture.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.nn;
import mimic.optim;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.reinforce;

using namespace mimic;
namespace R = mimic::learners::reinforce;

namespace {
void dump_params(std::FILE* f, const policies::Policy& p) {
  for (const auto& info : p.params().infos()) {
    std::vector<float> v(p.params().values().begin() + info.offset,
                         p.params().values().begin() + info.offset + info.size);
    std::fwrite(v.data(), sizeof(float), v.size(), f);
  }
}
}  // namespace

TEST(ReinforceDump, DISABLED_OneIteration) {
  const char* dir = std::getenv("MIMIC_PG_DUMP");
  ASSERT_NE(dir, nullptr);
  const int epochs = std::atoi(std::getenv("MIMIC_PG_EPOCHS") ? std::getenv("MIMIC_PG_EPOCHS") : "5");
  auto env = std::move(envs::registry::make_env("inverted-pendulum-v4").value());
  auto [p, b] = fixture::rl_pair(4, 1, 64, 11, 12);
  const std::string d(dir);
  std::FILE* f = std::fopen((d + "/init.bin").c_str(), "wb");
  dump_params(f, *p);
  dump_params(f, *b);
  std::fclose(f);
  const int iters = std::atoi(std::getenv("MIMIC_PG_ITERS") ? std::getenv("MIMIC_PG_ITERS") : "1");
  R::ReinforceOptions o;
  if (const char* returns = std::getenv("MIMIC_PG_RETURNS")) {
    const auto mode = R::parse_return_normalization(returns);
    ASSERT_TRUE(mode) << mode.error().describe();
    o.return_normalization = *mode;
  }
  o.baseline_epochs = epochs;
  o.seed = 7;
  o.log_every = 0;
  learners::Trainer pt(*p, optim::adam(o.lr)), bt(*b, optim::adam(o.baseline_lr));
  core::Rng order(3);
  std::FILE* fb = std::fopen((d + "/batch.bin").c_str(), "wb");
  std::FILE* fp = std::fopen((d + "/perms.bin").c_str(), "wb");
  for (int it = 0; it < iters; ++it) {
    // The same rollouts train_reinforce draws at iteration `it` (streams of (seed, it)).
    learners::RolloutOptions ro;
    ro.episodes = o.num_trajs;
    ro.episode_length = o.episode_length;
    ro.env_seed = core::mix64(o.seed, 5000 + it);
    ro.policy_seed = core::mix64(o.seed, 6000 + it);
    const auto paths = learners::rollout(*env, p.get(), nullptr, ro);
    std::int64_t n = 0;
    for (const auto& path : paths) n += path.length;
    for (const auto& path : paths) {
      const std::int32_t len = path.length;
      std::fwrite(&len, 4, 1, fb);
    }
    for (const auto& path : paths) std::fwrite(path.obs.data(), 8, path.obs.size(), fb);
    for (const auto& path : paths) std::fwrite(path.actions.data(), 8, path.actions.size(), fb);
    core::Rng order_copy = order;
    for (int e = 0; e < epochs && n >= 64; ++e) {
      std::vector<std::int64_t> perm(n);
      order_copy.permutation(perm);
      std::fwrite(perm.data(), 8, perm.size(), fp);
    }
    o.start_iter = it;
    o.num_iters = it + 1;
    auto res = R::train_reinforce(*p, *b, *env, o, order, nullptr, {}, &pt, &bt);
    ASSERT_TRUE(res);
    std::printf("iteration %d: n = %lld, mean return %g\n", it, static_cast<long long>(n), res->mean_returns[0]);
  }
  std::fclose(fb);
  std::fclose(fp);
  f = std::fopen((d + "/after.bin").c_str(), "wb");
  dump_params(f, *p);
  dump_params(f, *b);
  std::fclose(f);
}
