// diffusion_bench: the ManiSkill-size ConditionalUnet1D ([64, 128, 256], E 64, kernel 5) with
// pred_horizon 16, obs_horizon 2 × obs_dim 11 and action dim 2, calling exactly what training and
// acting call: UnetInfer::forward (unet_forward), DiffusionPolicy::sample_chunks (ddpm_chunk,
// ddim_chunk: noise draw, network, scheduler; items = chunks) and the learner's train_step
// (gather, noise and timestep draw, forward, MSE, backward, AdamW; items = samples).
// Single-threaded (mimic never spawns threads).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <span>
#include <vector>
import mimic.core;
import mimic.policies;
import mimic.learners.diffusion;

namespace {

using namespace mimic;

constexpr int kObs = 11, kAct = 2, kTo = 2, kTp = 16;

policies::DiffusionSpec bench_spec() {
  policies::DiffusionSpec s;
  s.obs_dim = kObs;
  s.act_dim = kAct;
  s.obs_horizon = kTo;
  s.pred_horizon = kTp;
  s.action_horizon = 8;
  return s;  // MS-DP defaults otherwise: [64, 128, 256], E 64, squaredcos_cap_v2 with clipping
}

struct Fixture {
  policies::DiffusionPolicy policy{bench_spec()};
  std::vector<float> cond, x, out;
  std::vector<core::Rng> rngs;
  explicit Fixture(int batch) {
    core::Rng rng(1);
    policy.init(rng);
    cond.resize(static_cast<std::size_t>(batch) * kTo * kObs);
    x.resize(static_cast<std::size_t>(batch) * kTp * kAct);
    out.resize(x.size());
    rng.fill_normal(cond);
    rng.fill_normal(x);
    for (int i = 0; i < batch; ++i) rngs.push_back(rng.split(static_cast<std::uint64_t>(i)));
    policy.reserve(batch);
  }
};

// The inference pass sample_chunks runs once per denoising step, with float32 or bfloat16 weights.
void time_forward(benchmark::State& state, bool bf16) {
  const int batch = static_cast<int>(state.range(0));
  Fixture f(batch);
  policies::UnetInfer net(f.policy.net().layout());
  net.prepare(f.policy.params().values().data(), bf16);
  net.reserve(batch, kTp);
  const std::vector<std::int32_t> t = {50};
  for (auto _ : state) {
    net.forward(f.x.data(), t, f.cond.data(), batch, f.out.data());
    benchmark::DoNotOptimize(f.out.data());
  }
  state.SetItemsProcessed(state.iterations() * batch);
}

// sample_chunks on f (its sampler and weights already chosen); items = chunks.
void time_chunks(benchmark::State& state, Fixture& f, int batch) {
  for (auto _ : state) {
    f.policy.sample_chunks(f.cond, batch, f.out, f.rngs);
    benchmark::DoNotOptimize(f.out.data());
  }
  state.SetItemsProcessed(state.iterations() * batch);
}

void unet_forward(benchmark::State& state) { time_forward(state, false); }

// Beyond the list: the same calls with bfloat16 weights (UnetInfer's bf16 path).
void bf16_unet_forward(benchmark::State& state) { time_forward(state, true); }

void bf16_ddpm_chunk(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  Fixture f(batch);
  f.policy.set_bf16(true);
  time_chunks(state, f, batch);
}

void ddpm_chunk(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  Fixture f(batch);
  f.policy.set_sampler(policies::SamplerKind::ddpm);
  time_chunks(state, f, batch);
}

void ddim_chunk(benchmark::State& state) {
  const int steps = static_cast<int>(state.range(0)), batch = static_cast<int>(state.range(1));
  Fixture f(batch);
  f.policy.set_sampler(policies::SamplerKind::ddim, steps);
  time_chunks(state, f, batch);
}

void diffusion_train_step(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  // A synthetic chunk dataset of 2,000 windows; the recipe is MS-DP's (AdamW, warmup-cosine, EMA).
  learners::diffusion::ChunkData data;
  data.n = 2000;
  data.obs_dim = kObs;
  data.act_dim = kAct;
  data.obs_horizon = kTo;
  data.pred_horizon = kTp;
  core::Rng rng(2);
  data.obs.resize(static_cast<std::size_t>(data.n) * kTo * kObs);
  data.actions.resize(static_cast<std::size_t>(data.n) * kTp * kAct);
  rng.fill_normal(data.obs);
  rng.fill_normal(data.actions);
  auto recipe = learners::diffusion::maniskill_recipe();
  recipe.batch_size = batch;
  recipe.total_iters = 1000000;
  policies::DiffusionPolicy policy(bench_spec());
  policy.init(rng);
  learners::diffusion::Trainer trainer(policy, recipe, 3);
  for (auto _ : state) benchmark::DoNotOptimize(trainer.step(data));
  state.SetItemsProcessed(state.iterations() * batch);
}

}  // namespace

BENCHMARK(unet_forward)->Arg(1)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK(ddpm_chunk)->Arg(1)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK(ddim_chunk)->Args({10, 1})->Args({10, 64})->Unit(benchmark::kMillisecond);
BENCHMARK(diffusion_train_step)->Arg(256)->Unit(benchmark::kMillisecond);
BENCHMARK(bf16_unet_forward)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(bf16_ddpm_chunk)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
