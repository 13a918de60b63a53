module;
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <utility>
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

using Index = std::ptrdiff_t;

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

// acc (MR x NR) = op(A)[0:MR, 0:kc] · B[0:kc, 0:NR], with B rows ldb apart.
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

// C tile (mr x nr) = alpha·acc + beta·C; beta == 0 never reads C.
template <class T>
inline void write_tile(int mr, int nr, const Vec<T> (&acc)[kMR][2], T alpha, T beta, T* c, Index ldc) {
  if (nr == kNR<T>) {
    for (int r = 0; r < mr; ++r) {
      T* cr = c + r * ldc;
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
  for (int r = 0; r < mr; ++r) {
    alignas(64) T tmp[kNR<T>];
    store(tmp, acc[r][0]);
    store(tmp + kW<T>, acc[r][1]);
    T* cr = c + r * ldc;
    for (int j = 0; j < nr; ++j) cr[j] = beta != T(0) ? alpha * tmp[j] + beta * cr[j] : alpha * tmp[j];
  }
}

template <class T, int MR>
inline void tile(int nr, int kc, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, T alpha, T beta, T* c,
                 Index ldc) {
  Vec<T> acc[kMR][2];
  micro_kernel<T, MR>(kc, a, a_rs, a_cs, b, ldb, acc);
  write_tile<T>(MR, nr, acc, alpha, beta, c, ldc);
}

template <class T>
using TileFn = void (*)(int, int, const T*, Index, Index, const T*, Index, T, T, T*, Index);

template <class T, int... R>
constexpr auto make_tiles(std::integer_sequence<int, R...>) {
  return std::array<TileFn<T>, sizeof...(R)>{&tile<T, R + 1>...};
}

// C (m x n) = alpha·op(A)·B + beta·C for one k block (kc ≤ kKC), B (kc x n) row-major with rows ldb apart.
template <class T>
void gemm_block(int m, int n, int kc, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, T beta,
                T* c, Index ldc) {
  static constexpr auto tiles = make_tiles<T>(std::make_integer_sequence<int, kMR>{});
  alignas(64) T edge[kKC * kNR<T>];  // the last, partial column sliver of B, zero padded
  for (int ic = 0; ic < m; ic += kMC) {
    const int mc = std::min(kMC, m - ic);
    for (int j = 0; j < n; j += kNR<T>) {
      const int nr = std::min(kNR<T>, n - j);
      const T* bj = b + j;
      Index bld = ldb;
      if (nr < kNR<T>) {
        for (int p = 0; p < kc; ++p) {
          for (int q = 0; q < kNR<T>; ++q) edge[p * kNR<T> + q] = q < nr ? b[p * ldb + j + q] : T(0);
        }
        bj = edge;
        bld = kNR<T>;
      }
      for (int i = ic; i < ic + mc; i += kMR) {
        const int mr = std::min(kMR, ic + mc - i);
        tiles[mr - 1](nr, kc, a + i * a_rs, a_rs, a_cs, bj, bld, alpha, beta, c + i * ldc + j, ldc);
      }
    }
  }
}

// C (m x n) = alpha·A·Bᵀ + beta·C for few rows: each entry is a dot product along k of a row of A
// and a row of B, four B rows at a time so each A vector is loaded once per four products.
template <class T>
void gemm_dot(int m, int n, int k, T alpha, const T* a, Index lda, const T* b, Index ldb, T beta, T* c, Index ldc) {
  constexpr int w = kW<T>;
  for (int i = 0; i < m; ++i) {
    const T* ai = a + i * lda;
    int j = 0;
    for (; j + 4 <= n; j += 4) {
      const T* b0 = b + j * ldb;
      Vec<T> s0{}, s1{}, s2{}, s3{};
      int p = 0;
      for (; p + w <= k; p += w) {
        const Vec<T> av = load(ai + p);
        s0 += av * load(b0 + p);
        s1 += av * load(b0 + ldb + p);
        s2 += av * load(b0 + 2 * ldb + p);
        s3 += av * load(b0 + 3 * ldb + p);
      }
      T r[4] = {0, 0, 0, 0};
      for (int l = 0; l < w; ++l) {
        r[0] += s0[l];
        r[1] += s1[l];
        r[2] += s2[l];
        r[3] += s3[l];
      }
      for (; p < k; ++p) {
        r[0] += ai[p] * b0[p];
        r[1] += ai[p] * b0[ldb + p];
        r[2] += ai[p] * b0[2 * ldb + p];
        r[3] += ai[p] * b0[3 * ldb + p];
      }
      for (int q = 0; q < 4; ++q) {
        T* cij = c + i * ldc + j + q;
        *cij = beta != T(0) ? alpha * r[q] + beta * *cij : alpha * r[q];
      }
    }
    for (; j < n; ++j) {
      const T* bj = b + j * ldb;
      Vec<T> s{};
      int p = 0;
      for (; p + w <= k; p += w) s += load(ai + p) * load(bj + p);
      T r = 0;
      for (int l = 0; l < w; ++l) r += s[l];
      for (; p < k; ++p) r += ai[p] * bj[p];
      T* cij = c + i * ldc + j;
      *cij = beta != T(0) ? alpha * r + beta * *cij : alpha * r;
    }
  }
}

template <class T>
void scale_c(int m, int n, T beta, T* c, Index ldc) {
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) c[i * ldc + j] = beta != T(0) ? beta * c[i * ldc + j] : T(0);
  }
}

template <class T>
void gemm_impl(Trans ta, Trans tb, int m, int n, int k, T alpha, const T* a, int lda, const T* b, int ldb, T beta, T* c,
               int ldc) {
  core::check(m >= 0 && n >= 0 && k >= 0, "gemm: negative size");
  core::check(lda >= std::max(1, ta == Trans::no ? k : m), "gemm: lda smaller than the stored row of A");
  core::check(ldb >= std::max(1, tb == Trans::no ? n : k), "gemm: ldb smaller than the stored row of B");
  core::check(ldc >= std::max(1, n), "gemm: ldc smaller than n");
  if (m == 0 || n == 0) return;
  if (k == 0 || alpha == T(0)) {
    scale_c(m, n, beta, c, ldc);
    return;
  }
  const Index a_rs = ta == Trans::no ? lda : 1;
  const Index a_cs = ta == Trans::no ? 1 : lda;
  if (tb == Trans::no) {
    for (int p = 0; p < k; p += kKC) {
      const int kc = std::min(kKC, k - p);
      gemm_block<T>(m, n, kc, alpha, a + p * a_cs, a_rs, a_cs, b + Index(p) * ldb, ldb, p == 0 ? beta : T(1), c, ldc);
    }
    return;
  }
  if (ta == Trans::no && m <= 4) {
    gemm_dot<T>(m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
    return;
  }
  // Transposed B: copy each (kc x nc) block of op(B) into a row-major panel, then run the plain path.
  alignas(64) static thread_local T panel[kKC * kNC];
  for (int jc = 0; jc < n; jc += kNC) {
    const int nc = std::min(kNC, n - jc);
    for (int p = 0; p < k; p += kKC) {
      const int kc = std::min(kKC, k - p);
      for (int j = 0; j < nc; ++j) {
        const T* src = b + Index(jc + j) * ldb + p;
        for (int q = 0; q < kc; ++q) panel[q * kNC + j] = src[q];
      }
      gemm_block<T>(m, nc, kc, alpha, a + p * a_cs, a_rs, a_cs, panel, kNC, p == 0 ? beta : T(1), c + jc, ldc);
    }
  }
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
void gemm_naive(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
                float beta, float* c, int ldc) {
  gemm_naive_impl<float>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void gemm_naive(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b,
                int ldb, double beta, double* c, int ldc) {
  gemm_naive_impl<double>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

}  // namespace mimic::tensor
