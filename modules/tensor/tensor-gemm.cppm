module;
#include <cstddef>
export module mimic.tensor:gemm;

export namespace mimic::tensor {

/// Whether gemm reads an operand as stored (`no`) or as its transpose (`yes`).
enum class Trans { no, yes };

/// Row-major GEMM: C = alpha·op(A)·op(B) + beta·C with op(A) (m x k), op(B) (k x n), C (m x n).
/// A is stored (m x k, lda ≥ k) for Trans::no and (k x m, lda ≥ m) for Trans::yes; likewise B is
/// (k x n, ldb ≥ n) or (n x k, ldb ≥ k). beta == 0 overwrites C without reading it (NaN in C is
/// ignored). Never allocates; single-threaded; the result is a deterministic function of the inputs.
void gemm(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
          float beta, float* c, int ldc);
/// The float64 overload of gemm (same contract).
void gemm(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b, int ldb,
          double beta, double* c, int ldc);

/// Reference triple loop with the same contract as gemm (accumulates in T); for tests and benchmarks.
void gemm_naive(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
                float beta, float* c, int ldc);
/// The float64 overload of gemm_naive.
void gemm_naive(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b,
                int ldb, double beta, double* c, int ldc);

}  // namespace mimic::tensor

// Module-internal (not exported): the strided engine behind gemm, for the conv kernels.
namespace mimic::tensor {

using Index = std::ptrdiff_t;

// C = alpha·A'·B' + beta·C where element (i, p) of A' is a[i·a_rs + p·a_cs], (p, j) of B' is
// b[p·b_rs + j·b_cs] and (i, j) of C is c[i·c_rs + j·c_cs]. Any strides; no aliasing of C.
void gemm_strided(int m, int n, int k, float alpha, const float* a, Index a_rs, Index a_cs, const float* b, Index b_rs,
                  Index b_cs, float beta, float* c, Index c_rs, Index c_cs);
void gemm_strided(int m, int n, int k, double alpha, const double* a, Index a_rs, Index a_cs, const double* b,
                  Index b_rs, Index b_cs, double beta, double* c, Index c_rs, Index c_cs);

}  // namespace mimic::tensor
