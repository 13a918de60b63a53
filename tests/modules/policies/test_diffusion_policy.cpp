#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <span>
#include <vector>

#include "diffusion_fixture.h"
import mimic.core;
import mimic.policies;

// Acting of the diffusion policy: the observation queue, batched re-planning (one network call
// per denoising step for all envs), batch-independent rows, and no heap allocation inside the
// sampling loop (a counting operator new in this test binary).
using namespace mimic;

namespace {
std::atomic<long> g_allocs{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using diffusion_fixture::tiny_spec;

}  // namespace

TEST(DiffusionPolicy, QueueRepeatsTheFirstObservation) {
  policies::ObsQueue q(2, 3, 4);
  const std::vector<float> a = {1, 2, 3}, b = {4, 5, 6};
  EXPECT_EQ(q.size(0), 0);
  q.add(0, a);
  EXPECT_EQ(q.size(0), 4);
  for (int s = 0; s < 4; ++s)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(q.stack(0)[s * 3 + k], a[k]);
  q.add(0, b);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(q.stack(0)[0 * 3 + k], a[k]);
    EXPECT_EQ(q.stack(0)[3 * 3 + k], b[k]);  // newest last
  }
  q.clear(0);
  q.add(0, b);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(q.stack(0)[0 * 3 + k], b[k]);
  EXPECT_EQ(q.size(1), 0);
}

TEST(DiffusionPolicy, ReplansAllEnvsInOneBatchedCallPerStep) {
  policies::DiffusionPolicy p(tiny_spec());
  core::Rng rng(1);
  p.init(rng);
  p.set_sampler(policies::SamplerKind::ddim, 3);
  const int n = 5;
  std::vector<double> obs(n * 3, 0.25), act(n * 2);
  std::vector<core::Rng> rngs;
  for (int i = 0; i < n; ++i) rngs.push_back(rng.split(i));
  p.reset(n);
  p.act(obs, n, act, rngs);
  EXPECT_EQ(p.network_calls(), 3);  // not n × 3
  EXPECT_EQ(p.chunks_sampled(), n);
  for (int s = 1; s < 4; ++s) p.act(obs, n, act, rngs);  // the rest of the 4-action chunk
  EXPECT_EQ(p.network_calls(), 3);
  p.act(obs, n, act, rngs);
  EXPECT_EQ(p.network_calls(), 6);
  EXPECT_EQ(p.chunks_sampled(), 2 * n);
  // An env reset alone re-plans alone (still one call per step).
  p.reset_env(2);
  p.act(obs, n, act, rngs);
  EXPECT_EQ(p.chunks_sampled(), 2 * n + 1);
  EXPECT_EQ(p.network_calls(), 9);
}

TEST(DiffusionPolicy, RowsDoNotDependOnTheBatch) {
  for (auto kind : {policies::SamplerKind::ddpm, policies::SamplerKind::ddim}) {
    policies::DiffusionPolicy p(tiny_spec());
    core::Rng rng(2);
    p.init(rng);
    p.set_sampler(kind, 5);
    const int n = 4;
    std::vector<float> cond(n * 2 * 3), all(n * 8 * 2), one(8 * 2);
    rng.fill_normal(cond);
    std::vector<core::Rng> rngs;
    for (int i = 0; i < n; ++i) rngs.push_back(core::Rng(7).split(i));
    p.sample_chunks(cond, n, all, rngs);
    for (int i = 0; i < n; ++i) {
      std::vector<core::Rng> r1 = {core::Rng(7).split(i)};
      p.sample_chunks(std::span<const float>(cond).subspan(i * 6, 6), 1, one, r1);
      for (int k = 0; k < 16; ++k) EXPECT_NEAR(one[k], all[i * 16 + k], 1e-4);
    }
  }
}

TEST(DiffusionPolicy, SamplingLoopDoesNotAllocate) {
  policies::DiffusionPolicy p(tiny_spec());
  core::Rng rng(3);
  p.init(rng);
  const int n = 6;
  std::vector<float> cond(n * 6), out(n * 16);
  rng.fill_normal(cond);
  std::vector<core::Rng> rngs(n);
  for (auto kind : {policies::SamplerKind::ddim, policies::SamplerKind::ddpm}) {
    p.set_sampler(kind, 10);
    p.sample_chunks(cond, n, out, rngs);  // warm-up: sizes the buffers and packs the weights
    g_allocs = 0;
    g_counting = true;
    p.sample_chunks(cond, n, out, rngs);
    g_counting = false;
    EXPECT_EQ(g_allocs.load(), 0);
  }
  for (float v : out) EXPECT_TRUE(std::isfinite(v));
}

TEST(DiffusionPolicy, MinMaxNormalisationRoundTrips) {
  auto s = tiny_spec();
  const std::vector<float> rows = {0, 5, -1, 2, 3, 9};
  policies::fit_min_max(rows, 2, s.act_min, s.act_max);
  EXPECT_EQ(s.act_min, (std::vector<float>{-1, 2}));  // per column of (3 x 2) rows
  EXPECT_FLOAT_EQ(s.act_max[0], 3.0f + 1e-6f);
  policies::DiffusionPolicy p(s);
  auto x = rows;
  p.normalize_actions(x);
  EXPECT_NEAR(x[2], -1.0f, 1e-6);
  EXPECT_NEAR(x[0], -0.5f, 1e-6);
  EXPECT_NEAR(x[4], 1.0f, 1e-5);
  p.unnormalize_actions(x);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], rows[i], 1e-5);
}
