module;
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <utility>

module mimic.tensor;

import :simd;
import :isa;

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

using namespace simd;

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
void gemm_block(int m, int n, int kc, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, T beta, T* c,
                Out o) {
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

// Shape classes, by measurement (tensor_gemm_bench, one thread, this Zen 3): the packed path
// (tensor-gemm_packed.cpp) wins once every dimension fills a register tile — 1.1-1.3x at m >= 256
// (256^3, 1024 x 256 x 256 with Bᵀ, 256 x 256 x 1024 with Aᵀ) — because it reads both operands
// from contiguous panels whatever their strides. Below 128 rows packing B costs more than it saves
// (64^3: 0.7x; the MLP steps at batch 32 and 64: ~6 % slower), and below 128 in k (the weight
// gradients of small batches) it was not shown to win under the load we measured at, so those,
// and products with few columns, stay on the unpacked paths below.
inline bool use_packed(int m, int n, int k) { return m >= 128 && n >= 16 && k >= 128; }

// The general driver: C = alpha·A'·B' + beta·C for any element strides of A' (m x k), B' (k x n)
// and C (m x n).
template <class T>
void strided_impl(int m, int n, int k, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index b_rs, Index b_cs,
                  T beta, T* c, Out o) {
  if (m == 0 || n == 0) return;
  if (k == 0 || alpha == T(0)) {
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) {
        T& cij = c[i * o.rs + j * o.cs];
        cij = beta != T(0) ? beta * cij : T(0);
      }
    return;
  }
  if (use_packed(m, n, k)) {
    gemm_packed(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, o, Epilogue<T>{});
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

void check_args(Trans ta, Trans tb, int m, int n, int k, int lda, int ldb, int ldc) {
  core::check(m >= 0 && n >= 0 && k >= 0, "gemm: negative size");
  core::check(lda >= std::max(1, ta == Trans::no ? k : m), "gemm: lda smaller than the stored row of A");
  core::check(ldb >= std::max(1, tb == Trans::no ? n : k), "gemm: ldb smaller than the stored row of B");
  core::check(ldc >= std::max(1, n), "gemm: ldc smaller than n");
}

template <class T>
void gemm_impl(Trans ta, Trans tb, int m, int n, int k, T alpha, const T* a, int lda, const T* b, int ldb, T beta, T* c,
               int ldc) {
  check_args(ta, tb, m, n, k, lda, ldb, ldc);
  const Index a_rs = ta == Trans::no ? lda : 1, a_cs = ta == Trans::no ? 1 : lda;
  const Index b_rs = tb == Trans::no ? ldb : 1, b_cs = tb == Trans::no ? 1 : ldb;
  strided_impl<T>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, Out{ldc, 1});
}

}  // namespace

void gemm_fused(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
                float beta, float* c, int ldc, const float* bias, bool relu) {
  check_args(ta, tb, m, n, k, lda, ldb, ldc);
  core::check(k >= 1, "gemm_fused: k must be at least 1");
  if (m == 0 || n == 0) return;
  const Index a_rs = ta == Trans::no ? lda : 1, a_cs = ta == Trans::no ? 1 : lda;
  const Index b_rs = tb == Trans::no ? ldb : 1, b_cs = tb == Trans::no ? 1 : ldb;
  if (use_packed(m, n, k)) {
    gemm_packed(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, Out{ldc, 1}, Epilogue<float>{bias, relu});
    return;
  }
  strided_impl<float>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, Out{ldc, 1});
  if (bias == nullptr && !relu) return;
  for (int i = 0; i < m; ++i) {
    float* row = c + static_cast<Index>(i) * ldc;
    for (int j = 0; j < n; ++j) {
      float x = bias != nullptr ? row[j] + bias[j] : row[j];
      row[j] = relu && x < 0.0f ? 0.0f : x;
    }
  }
}

void gemm(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
          float beta, float* c, int ldc) {
  gemm_impl<float>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void gemm(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b, int ldb,
          double beta, double* c, int ldc) {
  gemm_impl<double>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void gemm_strided(int m, int n, int k, float alpha, const float* a, Index a_rs, Index a_cs, const float* b, Index b_rs,
                  Index b_cs, float beta, float* c, Index c_rs, Index c_cs) {
  strided_impl<float>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, Out{c_rs, c_cs});
}
void gemm_strided(int m, int n, int k, double alpha, const double* a, Index a_rs, Index a_cs, const double* b,
                  Index b_rs, Index b_cs, double beta, double* c, Index c_rs, Index c_cs) {
  strided_impl<double>(m, n, k, alpha, a, a_rs, a_cs, b, b_rs, b_cs, beta, c, Out{c_rs, c_cs});
}
}  // namespace mimic::tensor
