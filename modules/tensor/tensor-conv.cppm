module;
#include <cstdint>
export module mimic.tensor:conv;

import :shape;
import :view;

// 1-D convolution and group normalisation kernels for the diffusion U-Net, PyTorch semantics
// (cross-correlation, zero padding, dilation 1, groups 1). Forward kernels overwrite their
// outputs; *_backward kernels ADD into dx, dw, dbias (llm.c style); an empty view (data ==
// nullptr) skips that gradient. The conv kernels keep a per-thread packed-weight workspace that
// grows to the largest layer seen: it allocates on first use only, never in a warmed-up loop.
export namespace mimic::tensor {

/// Output length of conv1d: (length + 2·padding − kernel) / stride + 1.
std::int64_t conv1d_out_length(std::int64_t length, std::int64_t kernel, int stride, int padding);
/// Output length of conv_transpose1d: (length − 1)·stride − 2·padding + kernel (output_padding 0).
std::int64_t conv_transpose1d_out_length(std::int64_t length, std::int64_t kernel, int stride, int padding);

/// out (B, Cout, Lout) = conv1d(x (B, Cin, L), w (Cout, Cin, K)) + bias (Cout or empty).
template <class T>
void conv1d_forward(View<T> out, In<T> x, In<T> w, In<T> bias, int stride, int padding);
/// Backward of conv1d given dout (B, Cout, Lout): dx (B, Cin, L) +=, dw (Cout, Cin, K) +=, dbias (Cout) +=.
template <class T>
void conv1d_backward(View<T> dx, View<T> dw, View<T> dbias, In<T> dout, In<T> x, In<T> w, int stride, int padding);

/// out (B, Cout, Lout) = conv_transpose1d(x (B, Cin, L), w (Cin, Cout, K)) + bias (Cout or empty).
template <class T>
void conv_transpose1d_forward(View<T> out, In<T> x, In<T> w, In<T> bias, int stride, int padding);
/// Backward of conv_transpose1d given dout (B, Cout, Lout): dx (B, Cin, L) +=, dw (Cin, Cout, K) +=, dbias +=.
template <class T>
void conv_transpose1d_backward(View<T> dx, View<T> dw, View<T> dbias, In<T> dout, In<T> x, In<T> w, int stride,
                               int padding);

/// GroupNorm over x (B, C) or (B, C, L): per sample and group of C/G channels, statistics over
/// (C/G × L) with the biased variance, then out = (x − μ)·rstd·gamma[c] + beta[c]. Writes mean and
/// rstd = 1/√(σ² + eps), both (B, G), for the backward. gamma/beta (C) may be empty (1 and 0).
template <class T>
void group_norm_forward(View<T> out, View<T> mean, View<T> rstd, In<T> x, In<T> gamma, In<T> beta, int groups,
                        T eps = T(1e-5));
/// Backward of group_norm_forward: dx +=, dgamma (C) +=, dbeta (C) +=, from dout, x and the saved
/// mean/rstd (B, G).
template <class T>
void group_norm_backward(View<T> dx, View<T> dgamma, View<T> dbeta, In<T> dout, In<T> x, In<T> mean, In<T> rstd,
                         In<T> gamma, int groups);

}  // namespace mimic::tensor
