module;
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <utility>

module mimic.tensor;

import :simd;

// The few-row GEMM paths: dot products for A·Bᵀ (batch-1 inference with PyTorch's (out, in)
// weights) and the axpy form for A·B with B rows contiguous.

namespace mimic::tensor::simd {

// C = alpha·A·Bᵀ + beta·C with A (m x k) and B (n x k) both k-contiguous, for few rows or few
// columns: dot products along k, eight B rows at a time so each A vector is loaded once per eight
// and eight independent accumulators hide the FMA latency.
template <class T, int G>
inline void dot_group(int k, const T* ai, const T* b, Index ldb, T alpha, T beta, T* c, Index c_cs) {
  constexpr int w = kW<T>;
  Vec<T> s[G] = {};
  int p = 0;
  for (; p + w <= k; p += w) {
    const Vec<T> av = load(ai + p);
#pragma clang loop unroll(full)
    for (int q = 0; q < G; ++q) s[q] += av * load(b + q * ldb + p);
  }
  if (p < k) {
    const int rest = k - p;
    const Vec<T> av = load_partial(ai + p, rest);
#pragma clang loop unroll(full)
    for (int q = 0; q < G; ++q) s[q] += av * load_partial(b + q * ldb + p, rest);
  }
  if constexpr (G == 8) {
    T r[8];
    hsum8<T>(s, r);
    for (int q = 0; q < 8; ++q) put(c + q * c_cs, r[q], alpha, beta);
  } else {
    for (int q = 0; q < G; ++q) put(c + q * c_cs, hsum<T>(s[q]), alpha, beta);
  }
}

template <class T>
void gemm_dot(int m, int n, int k, T alpha, const T* a, Index lda, const T* b, Index ldb, T beta, T* c, Out o) {
  for (int i = 0; i < m; ++i) {
    const T* ai = a + i * lda;
    T* ci = c + i * o.rs;
    int j = 0;
    for (; j + 8 <= n; j += 8) dot_group<T, 8>(k, ai, b + j * ldb, ldb, alpha, beta, ci + j * o.cs, o.cs);
    if (j + 4 <= n) {
      dot_group<T, 4>(k, ai, b + j * ldb, ldb, alpha, beta, ci + j * o.cs, o.cs);
      j += 4;
    }
    if (j + 2 <= n) {
      dot_group<T, 2>(k, ai, b + j * ldb, ldb, alpha, beta, ci + j * o.cs, o.cs);
      j += 2;
    }
    if (j < n) dot_group<T, 1>(k, ai, b + j * ldb, ldb, alpha, beta, ci + j * o.cs, o.cs);
  }
}

// C[i, j0 : j0 + NV·W] for one row i: Σ_p A'[i, p]·B'[p, :] with NV accumulators (axpy form).
// With Partial, the final vector holds only `last` < W columns (masked loads and scalar stores).
template <class T, int NV, bool Partial = false>
inline void gemv_chunk(int k, const T* a, Index a_cs, const T* b, Index ldb, int last, T alpha, T beta, T* c, Out o) {
  constexpr int w = kW<T>;
  Vec<T> s[NV] = {};
  for (int p = 0; p < k; ++p) {
    const T av = a[p * a_cs];
    const T* bp = b + p * ldb;
#pragma clang loop unroll(full)
    for (int v = 0; v < NV - 1; ++v) s[v] += av * load(bp + v * w);
    if constexpr (Partial) {
      s[NV - 1] += av * load_partial(bp + (NV - 1) * w, last);
    } else {
      s[NV - 1] += av * load(bp + (NV - 1) * w);
    }
  }
  if (!Partial && o.cs == 1 && beta == T(0)) {
    for (int v = 0; v < NV; ++v) store(c + v * w, alpha * s[v]);
    return;
  }
  for (int v = 0; v < NV; ++v) {
    const int count = Partial && v == NV - 1 ? last : w;
    for (int l = 0; l < count; ++l) put(c + (v * w + l) * o.cs, s[v][l], alpha, beta);
  }
}

// C = alpha·A'·B' + beta·C for very few rows, B' (k x n) with unit column stride.
template <class T>
void gemv_rows(int m, int n, int k, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, T beta, T* c,
               Out o) {
  constexpr int w = kW<T>;
  for (int i = 0; i < m; ++i) {
    const T* ai = a + i * a_rs;
    T* ci = c + i * o.rs;
    int j = 0;
    // A wide chunk reads each B row as one sequential stream (kind to the L2 prefetcher); 16
    // accumulators fit the 32 AVX-512 registers, 8 fit the 16 AVX2 ones.
    constexpr int wide = kVecBytes == 64 ? 16 : 8;
    for (; j + wide * w <= n; j += wide * w)
      gemv_chunk<T, wide>(k, ai, a_cs, b + j, ldb, w, alpha, beta, ci + j * o.cs, o);
    for (; j + 8 * w <= n; j += 8 * w) gemv_chunk<T, 8>(k, ai, a_cs, b + j, ldb, w, alpha, beta, ci + j * o.cs, o);
    for (; j + 2 * w <= n; j += 2 * w) gemv_chunk<T, 2>(k, ai, a_cs, b + j, ldb, w, alpha, beta, ci + j * o.cs, o);
    if (j + w <= n) {
      gemv_chunk<T, 1>(k, ai, a_cs, b + j, ldb, w, alpha, beta, ci + j * o.cs, o);
      j += w;
    }
    if (j < n) gemv_chunk<T, 1, true>(k, ai, a_cs, b + j, ldb, n - j, alpha, beta, ci + j * o.cs, o);
  }
}

template void gemm_dot<float>(int, int, int, float, const float*, Index, const float*, Index, float, float*, Out);
template void gemm_dot<double>(int, int, int, double, const double*, Index, const double*, Index, double, double*, Out);
template void gemv_rows<float>(int, int, int, float, const float*, Index, Index, const float*, Index, float, float*,
                               Out);
template void gemv_rows<double>(int, int, int, double, const double*, Index, Index, const double*, Index, double,
                                double*, Out);

}  // namespace mimic::tensor::simd
