module;
#include <span>
export module mimic.nn:kernels;

export namespace mimic::nn {

/// Elementwise activation of a layer.
enum class Activation { none, relu, tanh, mish };

/// Lower-case name ("relu").
const char* activation_name(Activation a);

// llm.c-style kernels: outputs first, d-prefixed gradients, raw row-major buffers. They never
// allocate. Shapes: B = batch rows, `in`/`out` feature widths; weights are PyTorch's (out x in).

/// out (B x out) = inp (B x in) · weightᵀ + bias. `bias` may be null. `weight_t` (in x transpose_ld(out) floats,
/// or null) is scratch for a transposed copy of the weight, used on the fast path for larger batches.
void linear_forward(float* out, const float* inp, const float* weight, const float* bias, int B, int in, int out_dim,
                    float* weight_t = nullptr);

/// linear_forward followed by ReLU, fused into one pass after the GEMM (bias must be non-null).
void linear_relu_forward(float* out, const float* inp, const float* weight, const float* bias, int B, int in,
                         int out_dim, float* weight_t = nullptr);

/// Few-row inference form of linear_forward (batch 1 in a control loop): dot products along `in`
/// straight from the (out x in) weight, eight outputs at a time, with ReLU fused when `relu`.
void linear_forward_rows(float* out, const float* inp, const float* weight, const float* bias, int B, int in,
                         int out_dim, bool relu);

/// dst (cols x rows, row stride ld_dst ≥ rows) = transpose of src (rows x cols, dense), row-major.
void transpose(float* dst, int ld_dst, const float* src, int rows, int cols);
/// The row stride linear_forward uses for a transposed weight with `rows` = out: padded off powers of two.
int transpose_ld(int rows);

/// dweight (out x in) += doutᵀ·inp; dbias (out) += column sums of dout (skipped when null);
/// dinp (B x in) += dout·weight, or = when `accumulate_dinp` is false; skipped when dinp is null.
void linear_backward(float* dinp, float* dweight, float* dbias, const float* dout, const float* inp,
                     const float* weight, int B, int in, int out_dim, bool accumulate_dinp = true);

/// post[i] = act(pre[i]) for n elements (in place allowed). ReLU propagates NaN (max(0, NaN) = NaN).
void activation_forward(Activation act, float* post, const float* pre, int n);

/// dpre[i] = dpost[i] · act'(pre[i]) (overwrites); `post` is act(pre) (used by relu and tanh).
/// In place (dpre == dpost) allowed.
void activation_backward(Activation act, float* dpre, const float* dpost, const float* pre, const float* post, int n);

/// Mean squared error over all n elements (F.mse_loss); writes dpred = 2·(pred − target)/n
/// (overwrites) when dpred is non-null. Returns the loss (accumulated in double).
float mse_forward_backward(float* dpred, const float* pred, const float* target, int n);

/// True when all n values are finite (no NaN, no ±Inf).
bool all_finite(const float* x, int n);

}  // namespace mimic::nn
