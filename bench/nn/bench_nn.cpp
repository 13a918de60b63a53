// nn_bench: the fused MLP train step (MSE and Gaussian NLL, each with Adam), batch-1 no-grad
// inference and square matmuls, calling exactly the functions the learners call. Items per second
// are samples per second (matmul: output rows per second). Single-threaded.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>
import mimic.core;
import mimic.tensor;
import mimic.nn;
import mimic.optim;
import mimic.dist;

void register_peak_benchmarks(std::size_t stream_bytes);  // bench_peak.cpp

namespace {

constexpr int kObs = 11, kHidden = 256, kAct = 2, kDataset = 10000;

// An in-memory dataset of 10,000 (obs, action) pairs and a model 11→256→256→out with Adam.
struct Fixture {
  mimic::nn::ParamSet params;
  mimic::nn::Mlp mlp;
  std::vector<float> obs, act;    // (kDataset x kObs), (kDataset x kAct)
  std::vector<float> xb, yb, dy;  // one minibatch: (B x kObs), (B x kAct), (B x out)
  mimic::core::Rng rng{1};
  explicit Fixture(int out, int max_batch) {
    mlp = mimic::nn::add_mlp(params, "trunk", {.in = kObs, .hidden = kHidden, .out = out, .depth = 2});
    mimic::nn::init_mlp(params, mlp, rng);
    obs.resize(std::size_t(kDataset) * kObs);
    act.resize(std::size_t(kDataset) * kAct);
    rng.fill_normal(obs);
    rng.fill_normal(act);
    xb.resize(std::size_t(max_batch) * kObs);
    yb.resize(std::size_t(max_batch) * kAct);
    dy.resize(std::size_t(max_batch) * out);
  }
  // A fresh random minibatch (with replacement), gathered into xb / yb.
  void gather(int batch) {
    for (int b = 0; b < batch; ++b) {
      const auto i = static_cast<std::size_t>(rng.below(kDataset));
      for (int j = 0; j < kObs; ++j) xb[b * kObs + j] = obs[i * kObs + j];
      for (int j = 0; j < kAct; ++j) yb[b * kAct + j] = act[i * kAct + j];
    }
  }
};

void mlp_train_step(benchmark::State& state, int batch) {
  Fixture f(kAct, batch);
  mimic::nn::MlpWorkspace ws(f.mlp, batch);
  mimic::optim::Optimizer adam(f.params, mimic::optim::adam(1e-3));
  const std::span<const float> x(f.xb.data(), std::size_t(batch) * kObs);
  float loss = 0;
  for (auto _ : state) {
    f.gather(batch);
    f.params.zero_grad();
    const auto fr = mimic::nn::mlp_forward(f.mlp, f.params, x, batch, ws);
    loss = mimic::nn::mse_forward_backward(f.dy.data(), fr.output.data(), f.yb.data(), batch * kAct);
    mimic::nn::mlp_backward(f.mlp, f.params, x, std::span<const float>(f.dy.data(), std::size_t(batch) * kAct), batch,
                            ws);
    adam.step(f.params);
  }
  benchmark::DoNotOptimize(loss);
  state.SetItemsProcessed(state.iterations() * batch);
}

void gaussian_train_step(benchmark::State& state, int batch) {
  Fixture f(2 * kAct, batch);
  mimic::nn::MlpWorkspace ws(f.mlp, batch);
  mimic::optim::Optimizer adam(f.params, mimic::optim::adam(1e-4));
  const std::span<const float> x(f.xb.data(), std::size_t(batch) * kObs);
  const std::size_t n_out = std::size_t(batch) * 2 * kAct;
  float loss = 0;
  for (auto _ : state) {
    f.gather(batch);
    f.params.zero_grad();
    const auto fr = mimic::nn::mlp_forward(f.mlp, f.params, x, batch, ws);
    loss = mimic::dist::gaussian_nll_forward_backward(std::span<float>(f.dy.data(), n_out), fr.output,
                                                      std::span<const float>(f.yb.data(), std::size_t(batch) * kAct),
                                                      batch, kAct, {});
    mimic::nn::mlp_backward(f.mlp, f.params, x, std::span<const float>(f.dy.data(), n_out), batch, ws);
    adam.step(f.params);
  }
  benchmark::DoNotOptimize(loss);
  state.SetItemsProcessed(state.iterations() * batch);
}

void mlp_infer(benchmark::State& state) {
  Fixture f(kAct, 1);
  mimic::nn::MlpWorkspace ws(f.mlp, 1);
  std::vector<float> y(kAct);
  std::size_t i = 0;
  for (auto _ : state) {
    // A different observation each call, as in a control loop.
    const std::span<const float> x(f.obs.data() + (i++ % kDataset) * kObs, kObs);
    benchmark::DoNotOptimize(mimic::nn::mlp_infer(f.mlp, f.params, x, y, 1, ws));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void matmul(benchmark::State& state, int n) {
  mimic::core::Rng rng(2);
  std::vector<float> a(std::size_t(n) * n), b(a.size()), c(a.size());
  rng.fill_normal(a);
  rng.fill_normal(b);
  for (auto _ : state) {
    mimic::tensor::gemm(mimic::tensor::Trans::no, mimic::tensor::Trans::no, n, n, n, 1.0f, a.data(), n, b.data(), n,
                        0.0f, c.data(), n);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["GFLOPs"] =
      benchmark::Counter(2.0 * n * n * n, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}

// Fixed names (no /real_time, /threads, /min_time suffixes): the peer script matches on them.
const bool kRegistered = [] {
  for (int b : {32, 64, 256, 1024})
    benchmark::RegisterBenchmark(("mlp_train_step/" + std::to_string(b)).c_str(), mlp_train_step, b);
  for (int b : {32, 64, 256, 1024})
    benchmark::RegisterBenchmark(("gaussian_train_step/" + std::to_string(b)).c_str(), gaussian_train_step, b);
  benchmark::RegisterBenchmark("mlp_infer/1", mlp_infer);
  for (int n : {64, 256, 1024}) benchmark::RegisterBenchmark(("matmul/" + std::to_string(n)).c_str(), matmul, n);
  // mlp_infer/1's floor: streaming the policy's weights (every parameter, float32) once from L2.
  register_peak_benchmarks(Fixture(kAct, 1).params.values().size() * sizeof(float));
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
