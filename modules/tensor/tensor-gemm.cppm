module;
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
