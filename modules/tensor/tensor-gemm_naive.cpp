module;
#include <cstddef>
module mimic.tensor;

// The reference triple loop every fast GEMM path is tested against: no blocking, no vectors,
// one running sum per output in k order.

namespace mimic::tensor {
namespace {

template <class T>
void gemm_naive_impl(Trans ta, Trans tb, int m, int n, int k, T alpha, const T* a, int lda, const T* b, int ldb, T beta,
                     T* c, int ldc) {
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

void gemm_naive(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
                float beta, float* c, int ldc) {
  gemm_naive_impl<float>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void gemm_naive(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b,
                int ldb, double beta, double* c, int ldc) {
  gemm_naive_impl<double>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

}  // namespace mimic::tensor
