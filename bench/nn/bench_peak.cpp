// The machine's own limits, measured in the same nn_bench run as the workloads they bound, so that
// nn_peer.py reports fractions of a measured peak instead of a clock-times-lanes assumption:
//   fma_peak/<bits>   independent fused multiply-adds on 12 vector accumulators (more than FMA
//                     latency × FMA pipes on any x86 core of the last decade); items = flops
//   l2_stream/<bytes> sums a buffer of <bytes> that fits L2 (not L1) with 8 accumulators, read
//                     again and again; items = bytes. Registered for the byte count of the policy
//                     MLP's weights, the floor of batch-1 inference (mlp_infer/1).
// The 512-bit variant is registered only when the CPU has AVX-512F (checked at run time).
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

namespace {

typedef float V8 __attribute__((vector_size(32), aligned(4)));
typedef float V16 __attribute__((vector_size(64), aligned(4)));

constexpr int kAcc = 12;
constexpr int kInner = 1000;  // FMAs per accumulator per call

// state: kAcc x lanes accumulators followed by the multiplier and the addend (one vector each).
// Only pointers cross the function boundary: 512-bit vectors by value would change the ABI.
template <class V>
__attribute__((always_inline)) inline void fma_loop(float* state) {
  constexpr int lanes = sizeof(V) / sizeof(float);
  V acc[kAcc], m, a;
  for (int r = 0; r < kAcc; ++r) std::memcpy(&acc[r], state + r * lanes, sizeof(V));
  std::memcpy(&m, state + kAcc * lanes, sizeof(V));
  std::memcpy(&a, state + (kAcc + 1) * lanes, sizeof(V));
  for (int i = 0; i < kInner; ++i) {
#pragma clang loop unroll(full)
    for (int r = 0; r < kAcc; ++r) acc[r] = __builtin_elementwise_fma(acc[r], m, a);
  }
  for (int r = 0; r < kAcc; ++r) std::memcpy(state + r * lanes, &acc[r], sizeof(V));
}

__attribute__((noinline)) void fma_run8(float* state) { fma_loop<V8>(state); }
__attribute__((noinline, target("avx512f"))) void fma_run16(float* state) { fma_loop<V16>(state); }

template <int Lanes>
void fma_peak(benchmark::State& state) {
  std::vector<float> s((kAcc + 2) * Lanes);
  for (int r = 0; r < kAcc; ++r)
    for (int l = 0; l < Lanes; ++l) s[r * Lanes + l] = 0.001f * static_cast<float>(r);
  // m slightly below 1 and a small: the values converge instead of overflowing, so no denormals.
  for (int l = 0; l < Lanes; ++l) {
    s[kAcc * Lanes + l] = 0.999f;
    s[(kAcc + 1) * Lanes + l] = 1e-3f;
  }
  for (auto _ : state) {
    if constexpr (Lanes == 8) {
      fma_run8(s.data());
    } else {
      fma_run16(s.data());
    }
    benchmark::DoNotOptimize(s.data());
  }
  const double flops = 2.0 * Lanes * kAcc * kInner;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * flops));
  state.counters["GFLOPs"] =
      benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}

__attribute__((noinline)) float sum_stream(const float* p, std::size_t n) {
  V8 s[8] = {};
  for (std::size_t i = 0; i + 64 <= n; i += 64) {
#pragma clang loop unroll(full)
    for (int r = 0; r < 8; ++r) {
      V8 v;
      std::memcpy(&v, p + i + 8 * r, sizeof v);
      s[r] += v;
    }
  }
  V8 t = s[0] + s[1] + s[2] + s[3] + s[4] + s[5] + s[6] + s[7];
  float out = 0;
  for (int l = 0; l < 8; ++l) out += t[l];
  return out;
}

void l2_stream(benchmark::State& state, std::size_t bytes) {
  const std::size_t n = (bytes / sizeof(float) + 63) / 64 * 64;
  std::vector<float> buf(n, 1.0f);
  for (auto _ : state) benchmark::DoNotOptimize(sum_stream(buf.data(), n));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n * sizeof(float)));
  state.counters["GBs"] =
      benchmark::Counter(static_cast<double>(n * sizeof(float)), benchmark::Counter::kIsIterationInvariantRate,
                         benchmark::Counter::kIs1000);
}

}  // namespace

/// Registers fma_peak/256 (and fma_peak/512 on AVX-512 CPUs) and l2_stream/<bytes>.
void register_peak_benchmarks(std::size_t stream_bytes) {
  benchmark::RegisterBenchmark("fma_peak/256", fma_peak<8>);
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) benchmark::RegisterBenchmark("fma_peak/512", fma_peak<16>);
  benchmark::RegisterBenchmark(("l2_stream/" + std::to_string(stream_bytes)).c_str(), l2_stream, stream_bytes);
}
