module;
#include <cstddef>
#include <span>
#include <string_view>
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

/// gemm with an epilogue fused into the final store: C = act(alpha·op(A)·op(B) + beta·C + bias), where
/// bias (n values, added to every row) may be null and act is ReLU when `relu` (x < 0 → 0, NaN stays).
/// Saves the extra pass over C that a separate bias/activation kernel makes. k ≥ 1.
void gemm_fused(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
                float beta, float* c, int ldc, const float* bias, bool relu);

/// The GEMM kernel variants this CPU runs, best last: a subset of "generic", "avx2", "avx512".
std::span<const char* const> kernel_variants();
/// The variant in use: the best this CPU runs, unless the MIMIC_KERNELS environment variable or
/// select_kernel_variant chose another. Variants differ in speed only: results are bitwise equal.
const char* kernel_variant();
/// Makes every thread's GEMM use `name` (one of kernel_variants()); false, and no change, otherwise.
bool select_kernel_variant(std::string_view name);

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
