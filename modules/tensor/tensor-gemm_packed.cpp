module;
#include <unistd.h>
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <type_traits>

module mimic.tensor;

import :simd;
import :isa;
import mimic.core;

// The packed GEMM (the BLIS loop nest): for each nc-wide column panel and kc-deep slice of k, B is
// packed once into NR-wide slivers (kc x NR, contiguous); for each mc-tall row block A is packed
// into MR-tall slivers; a register-blocked micro-kernel multiplies one A sliver by one B sliver
// into MR x NR accumulators. Packing reads any strides, so every transpose costs the same and the
// micro-kernel has one form. Why pack: reading B in place through a power-of-two row stride (n =
// 256, 1024) puts a sliver's rows into a few L1 sets, and a 1024-wide product then runs at a
// quarter of peak.
//
// Rounding is a function of the inputs and kKC only: every C element is one FMA chain over p in
// order within each kc slice, whatever the ISA variant's MR x NR, so AVX2 and AVX-512 hosts give
// bitwise-identical results. mc and nc come from the cache sizes the host reports and only change
// the order in which independent output blocks are visited.

namespace mimic::tensor::simd {
namespace {

constexpr int kKC = 256;  // k per slice (fixed: it sets the rounding; a 256 x 16 float sliver is 16 KB)

struct Blocking {
  int mc, nc;
};

long cache_bytes(int name, long fallback) {
  const long v = sysconf(name);
  return v > 0 ? v : fallback;
}

// mc: a packed A block (mc x kc) fills half of L2; nc: a packed B panel (kc x nc) half of L3
// (capped: beyond 4096 columns a bigger panel buys nothing).
template <class T>
Blocking blocking_for(int mr, int nr) {
  const long l2 = cache_bytes(_SC_LEVEL2_CACHE_SIZE, 512 * 1024);
  const long l3 = cache_bytes(_SC_LEVEL3_CACHE_SIZE, 8 * 1024 * 1024);
  const long per_row = kKC * static_cast<long>(sizeof(T));
  const int mc = static_cast<int>(std::clamp<long>(l2 / 2 / per_row / mr * mr, mr, 1024 / mr * mr));
  const int nc = static_cast<int>(std::clamp<long>(l3 / 2 / per_row / nr * nr, nr, 4096 / nr * nr));
  return {mc, nc};
}

// dst = A'[i0 : i0 + mc, p0 : p0 + kc] as MR-tall slivers, each (kc x MR) with the MR values of
// one p together; rows past m are zero.
template <class T>
void pack_a(T* dst, const T* a, Index a_rs, Index a_cs, int mc, int kc, int mr) {
  for (int i = 0; i < mc; i += mr) {
    const int rows = std::min(mr, mc - i);
    T* d = dst + static_cast<Index>(i) * kc;
    if (rows < mr) std::memset(d, 0, sizeof(T) * kc * mr);
    for (int r = 0; r < rows; ++r) {
      const T* src = a + (i + r) * a_rs;
      for (int p = 0; p < kc; ++p) d[p * mr + r] = src[p * a_cs];
    }
  }
}

typedef float F8 __attribute__((vector_size(32), aligned(4)));

// d[(p + r)·nr + q] = b[q·b_cs + p + r] for q, r < 8: eight k-contiguous columns of B' (a row-major
// weight read as Wᵀ) become eight rows of a sliver through an 8 x 8 register transpose, instead of
// 64 scalar writes one cache line apart.
inline void transpose8(float* d, int nr, const float* b, Index b_cs, int p) {
  F8 r[8];
  for (int q = 0; q < 8; ++q) std::memcpy(&r[q], b + q * b_cs + p, sizeof(F8));
  F8 t[8], u[8];
  for (int q = 0; q < 8; q += 2) {
    t[q] = __builtin_shufflevector(r[q], r[q + 1], 0, 8, 1, 9, 4, 12, 5, 13);
    t[q + 1] = __builtin_shufflevector(r[q], r[q + 1], 2, 10, 3, 11, 6, 14, 7, 15);
  }
  for (int q = 0; q < 8; q += 4) {
    u[q] = __builtin_shufflevector(t[q], t[q + 2], 0, 1, 8, 9, 4, 5, 12, 13);
    u[q + 1] = __builtin_shufflevector(t[q], t[q + 2], 2, 3, 10, 11, 6, 7, 14, 15);
    u[q + 2] = __builtin_shufflevector(t[q + 1], t[q + 3], 0, 1, 8, 9, 4, 5, 12, 13);
    u[q + 3] = __builtin_shufflevector(t[q + 1], t[q + 3], 2, 3, 10, 11, 6, 7, 14, 15);
  }
  for (int q = 0; q < 4; ++q) {
    const F8 lo = __builtin_shufflevector(u[q], u[q + 4], 0, 1, 2, 3, 8, 9, 10, 11);
    const F8 hi = __builtin_shufflevector(u[q], u[q + 4], 4, 5, 6, 7, 12, 13, 14, 15);
    std::memcpy(d + (p + q) * nr, &lo, sizeof(F8));
    std::memcpy(d + (p + q + 4) * nr, &hi, sizeof(F8));
  }
}

// The transposed-B sliver (b_rs == 1): 8 x 8 blocks where they fit, scalar for the rest.
template <class T>
void pack_b_cols(T* d, const T* b, Index b_rs, Index b_cs, int kc, int cols, int nr) {
  int q0 = 0;
  if constexpr (std::is_same_v<T, float>) {
    if (b_rs == 1) {
      for (; q0 + 8 <= cols; q0 += 8) {
        int p = 0;
        for (; p + 8 <= kc; p += 8) transpose8(d + q0, nr, b + q0 * b_cs, b_cs, p);
        for (int q = q0; q < q0 + 8; ++q)
          for (int pp = p; pp < kc; ++pp) d[pp * nr + q] = b[q * b_cs + pp];
      }
    }
  }
  for (int q = q0; q < cols; ++q) {  // B' stored transposed: read each column along p
    const T* src = b + q * b_cs;
    for (int p = 0; p < kc; ++p) d[p * nr + q] = src[p * b_rs];
  }
}

// dst = B'[p0 : p0 + kc, j0 : j0 + nc] as NR-wide slivers, each (kc x NR); columns past n are zero.
template <class T>
void pack_b(T* dst, const T* b, Index b_rs, Index b_cs, int kc, int nc, int nr) {
  for (int j = 0; j < nc; j += nr) {
    const int cols = std::min(nr, nc - j);
    T* d = dst + static_cast<Index>(j) * kc;
    if (b_cs == 1) {
      for (int p = 0; p < kc; ++p) {
        std::memcpy(d + p * nr, b + p * b_rs + j, sizeof(T) * cols);
        if (cols < nr) std::memset(d + p * nr + cols, 0, sizeof(T) * (nr - cols));
      }
      continue;
    }
    if (cols < nr) std::memset(d, 0, sizeof(T) * kc * nr);
    pack_b_cols(d, b + j * b_cs, b_rs, b_cs, kc, cols, nr);
  }
}

// The packing buffers: one pair per thread, sized for the largest blocking at first use and kept,
// so no GEMM after the first allocates.
template <class T>
struct Panels {
  std::unique_ptr<T[]> a, b;
  int mc = 0, nc = 0;
};

template <class T>
Panels<T>& panels(const KernelSet<T>& ks, const Blocking& bl) {
  static thread_local Panels<T> p;
  if (p.mc < bl.mc || p.nc < bl.nc) {
    p.a = std::make_unique<T[]>(static_cast<std::size_t>(bl.mc + ks.mr) * kKC);
    p.b = std::make_unique<T[]>(static_cast<std::size_t>(bl.nc + ks.nr) * kKC);
    p.mc = bl.mc;
    p.nc = bl.nc;
  }
  return p;
}

template <class T>
void packed_serial(int m, int n, int k, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index b_rs, Index b_cs,
                   T beta, T* c, Out o, const Epilogue<T>& epi) {
  const KernelSet<T>& ks = kernels<T>();
  static thread_local const KernelSet<T>* cached = nullptr;
  static thread_local Blocking bl{};
  if (cached != &ks) {
    bl = blocking_for<T>(ks.mr, ks.nr);
    cached = &ks;
  }
  Panels<T>& pn = panels<T>(ks, bl);
  for (int jc = 0; jc < n; jc += bl.nc) {
    const int nc = std::min(bl.nc, n - jc);
    for (int pc = 0; pc < k; pc += kKC) {
      const int kc = std::min(kKC, k - pc);
      pack_b(pn.b.get(), b + pc * b_rs + jc * b_cs, b_rs, b_cs, kc, nc, ks.nr);
      MacroArgs<T> args{};
      args.nc = nc;
      args.kc = kc;
      args.pb = pn.b.get();
      args.alpha = alpha;
      args.beta = pc == 0 ? beta : T(1);
      args.o = o;
      const bool last = pc + kKC >= k;
      args.bias = last && epi.bias != nullptr ? epi.bias + jc : nullptr;
      args.relu = last && epi.relu;
      for (int ic = 0; ic < m; ic += bl.mc) {
        args.mc = std::min(bl.mc, m - ic);
        pack_a(pn.a.get(), a + ic * a_rs + pc * a_cs, a_rs, a_cs, args.mc, kc, ks.mr);
        args.pa = pn.a.get();
        args.c = c + ic * o.rs + jc * o.cs;
        ks.macro(args);
      }
    }
  }
}

// One thread's share of a threaded product: a contiguous range of column (or row) units of C.
template <class T>
struct Share {
  int m, n, k;
  T alpha;
  const T* a;
  Index a_rs, a_cs;
  const T* b;
  Index b_rs, b_cs;
  T beta;
  T* c;
  Out o;
  Epilogue<T> epi;
  int unit;
  bool by_cols;
};

template <class T>
void run_share(void* ctx, int begin, int end) {
  const Share<T>& s = *static_cast<const Share<T>*>(ctx);
  const int lo = begin * s.unit, hi = std::min(s.by_cols ? s.n : s.m, end * s.unit);
  if (s.by_cols) {
    Epilogue<T> e = s.epi;
    if (e.bias != nullptr) e.bias += lo;
    packed_serial<T>(s.m, hi - lo, s.k, s.alpha, s.a, s.a_rs, s.a_cs, s.b + lo * s.b_cs, s.b_rs, s.b_cs, s.beta,
                     s.c + lo * s.o.cs, s.o, e);
  } else {
    packed_serial<T>(hi - lo, s.n, s.k, s.alpha, s.a + lo * s.a_rs, s.a_rs, s.a_cs, s.b, s.b_rs, s.b_cs, s.beta,
                     s.c + lo * s.o.rs, s.o, s.epi);
  }
}

// Threads split C into disjoint column (or row) ranges; every element is still one FMA chain over
// the same k slices, so the result is bitwise the same for any thread count.
template <class T>
void packed_impl(int m, int n, int k, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index b_rs, Index b_cs,
                 T beta, T* c, Out o, const Epilogue<T>& epi) {
  constexpr double kMinFlopsPerThread = 1 << 21;  // below ~2 MFLOP a thread costs more than it saves
  const int t = core::threads();
  if (t == 1 || 2.0 * m * n * k < 2 * kMinFlopsPerThread) {
    packed_serial<T>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, o, epi);
    return;
  }
  const KernelSet<T>& ks = kernels<T>();
  const bool by_cols = n >= m;
  const int unit = by_cols ? ks.nr : ks.mr, units = ((by_cols ? n : m) + unit - 1) / unit;
  Share<T> s{m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, o, epi, unit, by_cols};
  core::parallel_for(units, 1, &run_share<T>, &s);
}

}  // namespace

void gemm_packed(int m, int n, int k, float alpha, const float* a, Index a_rs, Index a_cs, const float* b, Index b_rs,
                 Index b_cs, float beta, float* c, Out o, const Epilogue<float>& epi) {
  packed_impl<float>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, o, epi);
}
void gemm_packed(int m, int n, int k, double alpha, const double* a, Index a_rs, Index a_cs, const double* b,
                 Index b_rs, Index b_cs, double beta, double* c, Out o, const Epilogue<double>& epi) {
  packed_impl<double>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, o, epi);
}

}  // namespace mimic::tensor::simd
