module;
#include <cstddef>
#include <cstring>
#include <utility>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif
module mimic.tensor:simd;

// Module-internal (not exported): the vector type, loads and reductions the GEMM paths share, and
// the few-row paths (tensor-gemv.cpp) the driver (tensor-gemm.cpp) dispatches to. Clang vector
// extensions, so the same source is AVX-512 code under x86-64-v4 and AVX2 code under x86-64-v3.

namespace mimic::tensor::simd {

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

// Loads p[0 : count) into the low lanes, zeroing the rest; never reads past p[count − 1].
// Non-template overloads, so the intrinsics bind here (a template would look them up where it is
// instantiated, outside this unit's global module fragment).
#if defined(__AVX512F__)
inline Vec<float> load_partial(const float* p, int count) {
  return (Vec<float>)_mm512_maskz_loadu_ps(static_cast<__mmask16>((1u << count) - 1u), p);
}
inline Vec<double> load_partial(const double* p, int count) {
  return (Vec<double>)_mm512_maskz_loadu_pd(static_cast<__mmask8>((1u << count) - 1u), p);
}
#else
template <class T>
inline Vec<T> load_partial(const T* p, int count) {
  Vec<T> v{};
  for (int l = 0; l < count; ++l) v[l] = p[l];
  return v;
}
#endif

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

// C = alpha·A·Bᵀ + beta·C with A (m x k, rows lda apart) and B (n x k, rows ldb apart) both
// k-contiguous: dot products along k, for few rows or few columns.
template <class T>
void gemm_dot(int m, int n, int k, T alpha, const T* a, Index lda, const T* b, Index ldb, T beta, T* c, Out o);
// C = alpha·A'·B' + beta·C for very few rows, A' through strides, B' (k x n) with unit column stride.
template <class T>
void gemv_rows(int m, int n, int k, T alpha, const T* a, Index a_rs, Index a_cs, const T* b, Index ldb, T beta, T* c,
               Out o);

}  // namespace mimic::tensor::simd
