module;
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <utility>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif
module mimic.tensor;

import mimic.core;

// A register-blocked GEMM written with clang vector extensions, so the same source becomes AVX-512
// (x86-64-v4) or AVX2 (x86-64-v3) code. Why not Eigen: its GEMM takes its blocking workspace from
// the heap above a small size, and the fused MLP train step must not allocate. Why this shape:
// row-major B with unit column stride is read in place (rows of a k x NR sliver stay in L1), A is
// read by scalar broadcasts through (row, column) strides, so Trans::yes on A costs nothing; only
// Trans::yes on B is transposed into a fixed thread-local panel. Few-row products with a transposed
// B (batch-1 inference, X·Wᵀ) are dot products along k and skip the panel entirely.

namespace mimic::tensor {
namespace {


#if defined(__AVX512F__)
constexpr int kVecBytes = 64;
constexpr int kMR = 8;  // 8 x 2 accumulators of 32 zmm registers
#else
constexpr int kVecBytes = 32;
constexpr int kMR = 6;  // 6 x 2 accumulators of 16 ymm registers
#endif

template <class T>
struct VecOf;
template <>
struct VecOf<float> {
  typedef float type __attribute__((vector_size(kVecBytes), aligned(4)));
};
template <>
struct VecOf<double> {
  typedef double type __attribute__((vector_size(kVecBytes), aligned(8)));
};
template <class T>
using Vec = typename VecOf<T>::type;
template <class T>
constexpr int kW = kVecBytes / static_cast<int>(sizeof(T));  // lanes per vector
template <class T>
constexpr int kNR = 2 * kW<T>;  // columns per micro-tile

constexpr int kKC = 256;  // k per block: a k x NR sliver of B is 32 KB (float) and stays in L1
constexpr int kNC = 256;  // columns of a transposed-B panel
constexpr int kMC = 128;  // rows of A per block (an L2-sized slice)

template <class T>
inline Vec<T> load(const T* p) {
  Vec<T> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T>
inline void store(T* p, Vec<T> v) {
  std::memcpy(p, &v, sizeof v);
}

template <class T>
inline Vec<T> load_partial(const T* p, int count) {  // lanes ≥ count are zero; never reads past p[count-1]
#if defined(__AVX512F__)
  if constexpr (sizeof(T) == 4) {
    return (Vec<T>)_mm512_maskz_loadu_ps(static_cast<__mmask16>((1u << count) - 1u), p);
  } else {
    return (Vec<T>)_mm512_maskz_loadu_pd(static_cast<__mmask8>((1u << count) - 1u), p);
  }
#else
  Vec<T> v{};
  for (int l = 0; l < count; ++l) v[l] = p[l];
  return v;
#endif
}

// Horizontal sum by halving shuffles in a fixed order (deterministic, no round trip through memory).
template <class V>
inline auto hsum_vec(V v) {
  constexpr int lanes = sizeof(V) / sizeof(v[0]);
  if constexpr (lanes == 16) {
    return hsum_vec(__builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7) +
                    __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15));
  } else if constexpr (lanes == 8) {
    return hsum_vec(__builtin_shufflevector(v, v, 0, 1, 2, 3) + __builtin_shufflevector(v, v, 4, 5, 6, 7));
  } else if constexpr (lanes == 4) {
    return hsum_vec(__builtin_shufflevector(v, v, 0, 1) + __builtin_shufflevector(v, v, 2, 3));
  } else {
    static_assert(lanes == 2);
    return v[0] + v[1];
  }
}
template <class T>
inline T hsum(Vec<T> v) {
  return hsum_vec(v);
}

// Eight horizontal sums at once: pairs of vectors are folded into one whose halves hold the two
// partial sums, three times, so 8 vectors become one holding 8 results (W ≥ 8) with 7 + 1 shuffle
// pairs instead of 8 separate reduction trees. Fixed order, so deterministic.
constexpr int fold_index(int w, int s, int second, int lane) {
  const int m = w / s, half = s / 2, j = lane / half, t = lane % half;
  return (j < m ? 0 : w) + (j % m) * s + t + second * half;
}
template <class V, int W, int S, std::size_t... L>
inline V fold(V u, V v, std::index_sequence<L...>) {
  return __builtin_shufflevector(u, v, fold_index(W, S, 0, int(L))...) +
         __builtin_shufflevector(u, v, fold_index(W, S, 1, int(L))...);
}
template <class T>
inline void hsum8(const Vec<T> (&s)[8], T (&r)[8]) {
  constexpr int w = kW<T>;
  if constexpr (w < 8) {
    for (int q = 0; q < 8; ++q) r[q] = hsum<T>(s[q]);
  } else {
    using V = Vec<T>;
    constexpr auto seq = std::make_index_sequence<w>{};
    const V a0 = fold<V, w, w>(s[0], s[1], seq), a1 = fold<V, w, w>(s[2], s[3], seq);
    const V a2 = fold<V, w, w>(s[4], s[5], seq), a3 = fold<V, w, w>(s[6], s[7], seq);
    const V b0 = fold<V, w, w / 2>(a0, a1, seq), b1 = fold<V, w, w / 2>(a2, a3, seq);
    V c = fold<V, w, w / 4>(b0, b1, seq);
    if constexpr (w == 16) c = fold<V, w, 2>(c, c, seq);
    for (int q = 0; q < 8; ++q) r[q] = c[q];
  }
}

template <class T>
inline void put(T* c, T v, T alpha, T beta) {
  *c = beta != T(0) ? alpha * v + beta * *c : alpha * v;
}

// Where a micro-tile's result goes: C[i, j] lives at c[i·rs + j·cs]. cs == 1 is the plain case;
// rs == 1 is a transposed store, used when the product is computed as Cᵀ = op(B)ᵀ·op(A)ᵀ.
struct Out {
  Index rs, cs;
};

// acc (MR x NR) = A'[0:MR, 0:kc] · B'[0:kc, 0:NR] with A' read through strides and B' rows ldb apart.
template <class T, int MR>
inline void micro_kernel(int kc, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, Vec<T> (&acc)[kMR][2]) {
  for (int r = 0; r < MR; ++r) acc[r][0] = acc[r][1] = Vec<T>{};
  for (int p = 0; p < kc; ++p) {
    const Vec<T> b0 = load(b + p * ldb);
    const Vec<T> b1 = load(b + p * ldb + kW<T>);
    const T* ap = a + p * a_cs;
#pragma clang loop unroll(full)
    for (int r = 0; r < MR; ++r) {
      const T av = ap[r * a_rs];
      acc[r][0] += av * b0;
      acc[r][1] += av * b1;
    }
  }
}

template <class T>
inline void write_tile(int mr, int nr, const Vec<T> (&acc)[kMR][2], T alpha, T beta, T* c, Out o) {
  if (nr == kNR<T> && o.cs == 1) {
    for (int r = 0; r < mr; ++r) {
      T* cr = c + r * o.rs;
      Vec<T> v0 = alpha * acc[r][0], v1 = alpha * acc[r][1];
      if (beta != T(0)) {
        v0 += beta * load(cr);
        v1 += beta * load(cr + kW<T>);
      }
      store(cr, v0);
      store(cr + kW<T>, v1);
    }
    return;
  }
  alignas(64) T tmp[kMR][kNR<T>];
  for (int r = 0; r < mr; ++r) {
    store(tmp[r], acc[r][0]);
    store(tmp[r] + kW<T>, acc[r][1]);
  }
  if (o.cs == 1) {
    for (int r = 0; r < mr; ++r)
      for (int q = 0; q < nr; ++q) put(c + r * o.rs + q, tmp[r][q], alpha, beta);
  } else {
    for (int q = 0; q < nr; ++q)
      for (int r = 0; r < mr; ++r) put(c + r * o.rs + q * o.cs, tmp[r][q], alpha, beta);
  }
}

template <class T, int MR>
inline void tile(int nr, int kc, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, T alpha, T beta, T* c,
                 Out o) {
  Vec<T> acc[kMR][2];
  micro_kernel<T, MR>(kc, a, a_rs, a_cs, b, ldb, acc);
  write_tile<T>(MR, nr, acc, alpha, beta, c, o);
}

template <class T>
using TileFn = void (*)(int, int, const T*, Index, Index, const T*, Index, T, T, T*, Out);

template <class T, int... R>
constexpr auto make_tiles(std::integer_sequence<int, R...>) {
  return std::array<TileFn<T>, sizeof...(R)>{&tile<T, R + 1>...};
}

// C (m x n) = alpha·A'·B' + beta·C over one k block (kc ≤ kKC); B' (kc x n) has unit column stride.
template <class T>
void gemm_block(int m, int n, int kc, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, T beta,
                T* c, Out o) {
  static constexpr auto tiles = make_tiles<T>(std::make_integer_sequence<int, kMR>{});
  alignas(64) T edge[kKC * kNR<T>];  // the last, partial column sliver of B', zero padded
  for (int ic = 0; ic < m; ic += kMC) {
    const int mc = std::min(kMC, m - ic);
    for (int j = 0; j < n; j += kNR<T>) {
      const int nr = std::min(kNR<T>, n - j);
      const T* bj = b + j;
      Index bld = ldb;
      if (nr < kNR<T>) {
        for (int p = 0; p < kc; ++p)
          for (int q = 0; q < kNR<T>; ++q) edge[p * kNR<T> + q] = q < nr ? b[p * ldb + j + q] : T(0);
        bj = edge;
        bld = kNR<T>;
      }
      for (int i = ic; i < ic + mc; i += kMR) {
        const int mr = std::min(kMR, ic + mc - i);
        tiles[mr - 1](nr, kc, a + i * a_rs, a_rs, a_cs, bj, bld, alpha, beta, c + i * o.rs + j * o.cs, o);
      }
    }
  }
}

// dst (kc x nc, rows ld apart)[q][j] = src[q·sq + j·sj]. When q is the contiguous index of src
// (a transpose) the copy goes in 8 x 8 blocks so reads and writes both stay within a few lines.
template <class T>
void pack(T* dst, Index ld, const T* src, Index sq, Index sj, int kc, int nc) {
  if (sq != 1) {
    for (int q = 0; q < kc; ++q)
      for (int j = 0; j < nc; ++j) dst[q * ld + j] = src[q * sq + j * sj];
    return;
  }
  for (int j0 = 0; j0 < nc; j0 += 8) {
    const int j1 = std::min(nc, j0 + 8);
    for (int q0 = 0; q0 < kc; q0 += 8) {
      const int q1 = std::min(kc, q0 + 8);
      for (int q = q0; q < q1; ++q)
        for (int j = j0; j < j1; ++j) dst[q * ld + j] = src[q + j * sj];
    }
  }
}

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
// `last` < W makes the final vector partial (masked).
template <class T, int NV>
inline void gemv_chunk(int k, const T* a, Index a_cs, const T* b, Index ldb, int last, T alpha, T beta, T* c, Out o) {
  constexpr int w = kW<T>;
  Vec<T> s[NV] = {};
  for (int p = 0; p < k; ++p) {
    const T av = a[p * a_cs];
    const T* bp = b + p * ldb;
#pragma clang loop unroll(full)
    for (int v = 0; v < NV - 1; ++v) s[v] += av * load(bp + v * w);
    s[NV - 1] += av * (last == w ? load(bp + (NV - 1) * w) : load_partial(bp + (NV - 1) * w, last));
  }
  if (o.cs == 1 && last == w && beta == T(0)) {
    for (int v = 0; v < NV; ++v) store(c + v * w, alpha * s[v]);
    return;
  }
  for (int v = 0; v < NV; ++v) {
    const int count = v == NV - 1 ? last : w;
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
    for (; j + 8 * w <= n; j += 8 * w) gemv_chunk<T, 8>(k, ai, a_cs, b + j, ldb, w, alpha, beta, ci + j * o.cs, o);
    for (; j + 2 * w <= n; j += 2 * w) gemv_chunk<T, 2>(k, ai, a_cs, b + j, ldb, w, alpha, beta, ci + j * o.cs, o);
    if (j < n) {
      const int last = std::min(w, n - j);
      gemv_chunk<T, 1>(k, ai, a_cs, b + j, ldb, last, alpha, beta, ci + j * o.cs, o);
      j += last;
    }
    if (j < n) gemv_chunk<T, 1>(k, ai, a_cs, b + j, ldb, n - j, alpha, beta, ci + j * o.cs, o);
  }
}

// All k blocks of C = alpha·A'·B' + beta·C (beta applies once, on the first block).
template <class T>
void gemm_unit_b(int m, int n, int k, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, T beta, T* c,
                 Out o) {
  if (m <= 2) {
    gemv_rows<T>(m, n, k, alpha, a, a_rs, a_cs, b, ldb, beta, c, o);
    return;
  }
  for (int p = 0; p < k; p += kKC) {
    const int kc = std::min(kKC, k - p);
    gemm_block<T>(m, n, kc, alpha, a + p * a_cs, a_rs, a_cs, b + p * ldb, ldb, p == 0 ? beta : T(1), c, o);
  }
}

// The general driver: C = alpha·A'·B' + beta·C for any element strides of A' (m x k), B' (k x n)
// and C (m x n).
template <class T>
void strided_impl(int m, int n, int k, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index b_rs,
                  Index b_cs, T beta, T* c, Out o) {
  if (m == 0 || n == 0) return;
  if (k == 0 || alpha == T(0)) {
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) {
        T& cij = c[i * o.rs + j * o.cs];
        cij = beta != T(0) ? beta * cij : T(0);
      }
    return;
  }
  const Out swapped{o.cs, o.rs};
  // Computing Cᵀ = B'ᵀ·A'ᵀ needs A'ᵀ with unit column stride (a_rs == 1); it also widens a narrow C.
  const bool swap = a_rs == 1 && (b_cs != 1 || (n < kNR<T> && m > n));
  if (b_cs == 1 && !swap) {
    gemm_unit_b<T>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, beta, c, o);
    return;
  }
  if (swap) {
    gemm_unit_b<T>(n, m, k, alpha, b, b_cs, b_rs, a, a_cs, beta, c, swapped);
    return;
  }
  // Both operands k-contiguous (A·Bᵀ): few rows or columns are dot products.
  if (a_cs == 1 && b_rs == 1 && (m <= 4 || n <= 4)) {
    gemm_dot<T>(m, n, k, alpha, a, a_rs, b, b_cs, beta, c, o);
    return;
  }
  // Otherwise copy the cheaper operand, a (kKC x kNC) block at a time, into a fixed thread-local
  // panel with unit column stride. Packing A' means computing Cᵀ, whose tiles are stored transposed
  // element by element (≈ m·n extra).
  alignas(64) static thread_local T panel[kKC * kNC];
  const bool pack_a = Index(m) * (k + n) < Index(n) * k;
  const int outer = pack_a ? m : n;
  for (int jc = 0; jc < outer; jc += kNC) {
    const int nc = std::min(kNC, outer - jc);
    for (int p = 0; p < k; p += kKC) {
      const int kc = std::min(kKC, k - p);
      const T bet = p == 0 ? beta : T(1);
      if (pack_a) {  // panel = A'ᵀ block; Cᵀ[:, jc:jc+nc] = B'ᵀ·panel
        pack(panel, kNC, a + jc * a_rs + p * a_cs, a_cs, a_rs, kc, nc);
        gemm_block<T>(n, nc, kc, alpha, b + p * b_rs, b_cs, b_rs, panel, kNC, bet, c + jc * o.rs, swapped);
      } else {  // panel = B' block; C[:, jc:jc+nc] = A'·panel
        pack(panel, kNC, b + p * b_rs + jc * b_cs, b_rs, b_cs, kc, nc);
        gemm_block<T>(m, nc, kc, alpha, a + p * a_cs, a_rs, a_cs, panel, kNC, bet, c + jc * o.cs, o);
      }
    }
  }
}

template <class T>
void gemm_impl(Trans ta, Trans tb, int m, int n, int k, T alpha, const T* a, int lda, const T* b, int ldb, T beta, T* c,
               int ldc) {
  core::check(m >= 0 && n >= 0 && k >= 0, "gemm: negative size");
  core::check(lda >= std::max(1, ta == Trans::no ? k : m), "gemm: lda smaller than the stored row of A");
  core::check(ldb >= std::max(1, tb == Trans::no ? n : k), "gemm: ldb smaller than the stored row of B");
  core::check(ldc >= std::max(1, n), "gemm: ldc smaller than n");
  const Index a_rs = ta == Trans::no ? lda : 1, a_cs = ta == Trans::no ? 1 : lda;
  const Index b_rs = tb == Trans::no ? ldb : 1, b_cs = tb == Trans::no ? 1 : ldb;
  strided_impl<T>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, Out{ldc, 1});
}

template <class T>
void gemm_naive_impl(Trans ta, Trans tb, int m, int n, int k, T alpha, const T* a, int lda, const T* b, int ldb,
                     T beta, T* c, int ldc) {
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      T s = 0;
      for (int p = 0; p < k; ++p) {
        const T av = ta == Trans::no ? a[Index(i) * lda + p] : a[Index(p) * lda + i];
        const T bv = tb == Trans::no ? b[Index(p) * ldb + j] : b[Index(j) * ldb + p];
        s += av * bv;
      }
      T& cij = c[Index(i) * ldc + j];
      cij = beta != T(0) ? alpha * s + beta * cij : alpha * s;
    }
  }
}

}  // namespace

void gemm(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
          float beta, float* c, int ldc) {
  gemm_impl<float>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void gemm(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b, int ldb,
          double beta, double* c, int ldc) {
  gemm_impl<double>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void gemm_strided(int m, int n, int k, float alpha, const float* a, Index a_rs, Index a_cs, const float* b,
                  Index b_rs, Index b_cs, float beta, float* c, Index c_rs, Index c_cs) {
  strided_impl<float>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, Out{c_rs, c_cs});
}
void gemm_strided(int m, int n, int k, double alpha, const double* a, Index a_rs, Index a_cs, const double* b,
                  Index b_rs, Index b_cs, double beta, double* c, Index c_rs, Index c_cs) {
  strided_impl<double>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, Out{c_rs, c_cs});
}
void gemm_naive(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
                float beta, float* c, int ldc) {
  gemm_naive_impl<float>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void gemm_naive(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b,
                int ldb, double beta, double* c, int ldc) {
  gemm_naive_impl<double>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

}  // namespace mimic::tensor
