module;
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string_view>

module mimic.tensor;

import :simd;
import :isa;

// The packed GEMM's micro- and macro-kernels, one source for every vector width (clang vector
// extensions), instantiated once per ISA inside functions that carry that ISA's target attribute,
// so one binary built for the baseline (x86-64-v3 by default) runs AVX-512 kernels where the CPU has
// them. Register blocking per variant (accumulators + B vectors + one broadcast ≤ registers):
//   avx512: 12 x 32 floats (24 of 32 zmm), 12 x 16 doubles;
//   avx2:    6 x 16 floats (12 of 16 ymm),  6 x 8 doubles;
//   generic: 4 x 8 floats (SSE2), for baselines below x86-64-v3.
// Every C element is one FMA chain over p (acc += a·b contracts to an FMA, and the stores use one
// expression form on every path), so variants differ in speed only, never in bits.

namespace mimic::tensor::simd {
namespace {

template <class T, int W>
struct VecT {
  typedef T type __attribute__((vector_size(W * sizeof(T)), aligned(sizeof(T))));
};

// Unaligned vector load/store as statements: a helper taking or returning a 512-bit vector by value
// would be an ABI change between the target-attributed variants and baseline code (a clang error).
#define MIMIC_VLOAD(v, p) std::memcpy(&(v), (p), sizeof(v))
#define MIMIC_VSTORE(p, v) std::memcpy((p), &(v), sizeof(v))

// One C value through the epilogue; the vector path below uses the same expressions lane-wise.
template <class T>
[[gnu::always_inline]] inline T finish(T acc, T alpha, T beta, const T* c, const T* bias, bool relu) {
  T x = alpha * acc;
  if (beta != T(0)) x = x + beta * *c;
  if (bias != nullptr) x = x + *bias;
  return relu && x < T(0) ? T(0) : x;
}

template <class T, int W, int MR, int NV>
[[gnu::always_inline]] inline void store_tile(typename VecT<T, W>::type (&acc)[MR][NV], int mr, int nr,
                                              const MacroArgs<T>& g, int i, int j) {
  using V = typename VecT<T, W>::type;
  constexpr int NR = W * NV;
  T* c = g.c + i * g.o.rs + j * g.o.cs;
  const T* bias = g.bias != nullptr ? g.bias + j : nullptr;
  if (nr == NR && g.o.cs == 1) {
    for (int r = 0; r < mr; ++r) {
      T* cr = c + r * g.o.rs;
#pragma clang loop unroll(full)
      for (int v = 0; v < NV; ++v) {
        V x = g.alpha * acc[r][v], y;
        if (g.beta != T(0)) {
          MIMIC_VLOAD(y, cr + v * W);
          x = x + g.beta * y;
        }
        if (bias != nullptr) {
          MIMIC_VLOAD(y, bias + v * W);
          x = x + y;
        }
        if (g.relu) x = x < T(0) ? V{} : x;
        MIMIC_VSTORE(cr + v * W, x);
      }
    }
    return;
  }
  alignas(64) T tmp[MR][NR];
  for (int r = 0; r < MR; ++r)
    for (int v = 0; v < NV; ++v) MIMIC_VSTORE(tmp[r] + v * W, acc[r][v]);
  for (int r = 0; r < mr; ++r)
    for (int q = 0; q < nr; ++q) {
      T* cij = c + r * g.o.rs + q * g.o.cs;
      *cij = finish(tmp[r][q], g.alpha, g.beta, cij, bias != nullptr ? bias + q : nullptr, g.relu);
    }
}

template <class T, int W, int MR, int NV>
[[gnu::always_inline]] inline void macro_body(const MacroArgs<T>& g) {
  using V = typename VecT<T, W>::type;
  constexpr int NR = W * NV;
  for (int j = 0; j < g.nc; j += NR) {
    const int nr = std::min(NR, g.nc - j);
    const T* bp = g.pb + static_cast<Index>(j) * g.kc;
    for (int i = 0; i < g.mc; i += MR) {
      const T* ap = g.pa + static_cast<Index>(i) * g.kc;
      V acc[MR][NV] = {};
      for (int p = 0; p < g.kc; ++p) {
        V bv[NV];
#pragma clang loop unroll(full)
        for (int v = 0; v < NV; ++v) MIMIC_VLOAD(bv[v], bp + p * NR + v * W);
#pragma clang loop unroll(full)
        for (int r = 0; r < MR; ++r) {
          const T av = ap[p * MR + r];
#pragma clang loop unroll(full)
          for (int v = 0; v < NV; ++v) acc[r][v] += av * bv[v];
        }
      }
      store_tile<T, W, MR, NV>(acc, std::min(MR, g.mc - i), nr, g, i, j);
    }
  }
}

#define MIMIC_AVX512 "avx512f,avx512vl,avx512bw,avx512dq,avx2,fma"
__attribute__((target(MIMIC_AVX512))) void macro_avx512_f(const MacroArgs<float>& g) {
  macro_body<float, 16, 12, 2>(g);
}
__attribute__((target(MIMIC_AVX512))) void macro_avx512_d(const MacroArgs<double>& g) {
  macro_body<double, 8, 12, 2>(g);
}
__attribute__((target("avx2,fma"))) void macro_avx2_f(const MacroArgs<float>& g) { macro_body<float, 8, 6, 2>(g); }
__attribute__((target("avx2,fma"))) void macro_avx2_d(const MacroArgs<double>& g) { macro_body<double, 4, 6, 2>(g); }
void macro_generic_f(const MacroArgs<float>& g) { macro_body<float, 4, 4, 2>(g); }
void macro_generic_d(const MacroArgs<double>& g) { macro_body<double, 2, 4, 2>(g); }
#undef MIMIC_AVX512
#undef MIMIC_VLOAD
#undef MIMIC_VSTORE

// Best first; index 0 is the generic fallback every x86-64 CPU runs.
constexpr KernelSet<float> kFloat[] = {
    {"generic", 4, 8, macro_generic_f}, {"avx2", 6, 16, macro_avx2_f}, {"avx512", 12, 32, macro_avx512_f}};
constexpr KernelSet<double> kDouble[] = {
    {"generic", 4, 4, macro_generic_d}, {"avx2", 6, 8, macro_avx2_d}, {"avx512", 12, 16, macro_avx512_d}};
constexpr const char* kNames[] = {"generic", "avx2", "avx512"};

bool cpu_runs(int v) {
  __builtin_cpu_init();
  if (v == 1) return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (v == 2)
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
           __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
  return true;
}

int best_variant() {
  int best = 0;
  for (int v = 0; v < 3; ++v)
    if (cpu_runs(v)) best = v;
  return best;
}

int find_variant(std::string_view name) {
  for (int v = 0; v < 3; ++v)
    if (name == kNames[v]) return v;
  return -1;
}

// The selected variant, shared by all threads. -1 until the first GEMM (or select_kernel_variant).
std::atomic<int> g_variant{-1};

int variant() {
  int v = g_variant.load(std::memory_order_acquire);
  if (v >= 0) return v;
  v = best_variant();
  if (const char* env = std::getenv("MIMIC_KERNELS"); env != nullptr && *env != '\0') {
    const int want = find_variant(env);
    if (want >= 0 && cpu_runs(want)) {
      v = want;
    } else {
      std::fprintf(stderr, "mimic: MIMIC_KERNELS=%s is not a kernel variant this CPU runs; using %s\n", env, kNames[v]);
    }
  }
  int expected = -1;
  g_variant.compare_exchange_strong(expected, v, std::memory_order_acq_rel);
  return g_variant.load(std::memory_order_acquire);
}

}  // namespace

template <>
const KernelSet<float>& kernels<float>() {
  return kFloat[variant()];
}
template <>
const KernelSet<double>& kernels<double>() {
  return kDouble[variant()];
}

}  // namespace mimic::tensor::simd

namespace mimic::tensor {

std::span<const char* const> kernel_variants() {
  static const char* list[3];
  static const int count = [] {
    int n = 0;
    for (int v = 0; v < 3; ++v)
      if (simd::cpu_runs(v)) list[n++] = simd::kNames[v];
    return n;
  }();
  return {list, static_cast<std::size_t>(count)};
}

const char* kernel_variant() { return simd::kNames[simd::variant()]; }

bool select_kernel_variant(std::string_view name) {
  const int v = simd::find_variant(name);
  if (v < 0 || !simd::cpu_runs(v)) return false;
  simd::g_variant.store(v, std::memory_order_release);
  return true;
}

}  // namespace mimic::tensor
