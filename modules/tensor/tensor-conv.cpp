module;
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>
module mimic.tensor;

import mimic.core;

// conv1d and conv_transpose1d as sums over kernel taps of strided GEMMs, one per (sample, tap):
// for tap k, output position t reads input position t·stride + k − padding, so the taps that fall
// into the zero padding are simply a shorter row range. No im2col buffer; the only workspace is the
// weight repacked per tap with a unit-stride output-channel axis. conv_transpose1d's forward is
// conv1d's input gradient and its input gradient is conv1d's forward (same weight layout), so the
// three routines below serve both.

namespace mimic::tensor {
namespace {

using I64 = std::int64_t;

struct ConvDims {
  I64 batch, out_ch, in_ch, taps, in_len, out_len;  // O, I, K, Lx, Ly in the formulas below
  int stride, padding;
};

struct TapRange {
  I64 lo, hi;  // output positions t in [lo, hi) whose input t·s + k − p lies inside [0, Lx)
};

TapRange tap_range(const ConvDims& d, I64 k) {
  const I64 s = d.stride, p = d.padding;
  const I64 lo = p - k > 0 ? (p - k + s - 1) / s : 0;
  const I64 last = d.in_len - 1 + p - k;
  const I64 hi = last < 0 ? 0 : std::min(d.out_len, last / s + 1);
  return {lo, std::max(lo, hi)};
}

template <class T>
T* workspace(int slot, I64 size) {  // grows, never shrinks: no allocation once warmed up
  thread_local std::vector<T> buffers[2];
  auto& b = buffers[slot];
  if (b.size() < std::size_t(size)) b.resize(std::size_t(size));
  return b.data();
}

// y[b, o, t] += Σ_i Σ_k w[o, i, k]·x[b, i, t·s + k − p];  w (O, I, K), x (B, I, Lx), y (B, O, Ly).
template <class T>
void conv_gather(const ConvDims& d, T* y, const T* x, const T* w) {
  const I64 O = d.out_ch, I = d.in_ch, K = d.taps;
  T* wt = workspace<T>(0, K * I * O);  // wt[k][i][o] = w[o, i, k]
  for (I64 o = 0; o < O; ++o)
    for (I64 i = 0; i < I; ++i)
      for (I64 k = 0; k < K; ++k) wt[(k * I + i) * O + o] = w[(o * I + i) * K + k];
  for (I64 b = 0; b < d.batch; ++b) {
    for (I64 k = 0; k < K; ++k) {
      const TapRange r = tap_range(d, k);
      if (r.hi <= r.lo) continue;
      // C[t, o] = y[b, o, t] (+)= A'[t, i] = x[b, i, t·s + k − p] times B'[i, o] = wt[k][i][o].
      gemm_strided(int(r.hi - r.lo), int(O), int(I), T(1), x + b * I * d.in_len + r.lo * d.stride + k - d.padding,
                   d.stride, d.in_len, wt + k * I * O, O, 1, T(1), y + b * O * d.out_len + r.lo, 1, d.out_len);
    }
  }
}

// dx[b, i, t·s + k − p] += Σ_o dy[b, o, t]·w[o, i, k].
template <class T>
void conv_scatter(const ConvDims& d, T* dx, const T* dy, const T* w) {
  const I64 O = d.out_ch, I = d.in_ch, K = d.taps;
  T* wk = workspace<T>(0, K * O * I);  // wk[k][o][i] = w[o, i, k]
  for (I64 o = 0; o < O; ++o)
    for (I64 i = 0; i < I; ++i)
      for (I64 k = 0; k < K; ++k) wk[(k * O + o) * I + i] = w[(o * I + i) * K + k];
  for (I64 b = 0; b < d.batch; ++b) {
    for (I64 k = 0; k < K; ++k) {
      const TapRange r = tap_range(d, k);
      if (r.hi <= r.lo) continue;
      // C[t, i] = dx[b, i, t·s + k − p] += A'[t, o] = dy[b, o, t] times B'[o, i] = wk[k][o][i]. Distinct
      // t of one tap hit distinct positions, so one GEMM never writes an element twice.
      gemm_strided(int(r.hi - r.lo), int(I), int(O), T(1), dy + b * O * d.out_len + r.lo, 1, d.out_len, wk + k * O * I,
                   I, 1, T(1), dx + b * I * d.in_len + r.lo * d.stride + k - d.padding, d.stride, d.in_len);
    }
  }
}

// dw[o, i, k] += Σ_b Σ_t dy[b, o, t]·x[b, i, t·s + k − p], accumulated per tap in a contiguous
// (K, O, I) workspace (unit-stride vector stores) and added into dw's (O, I, K) layout at the end.
template <class T>
void conv_wgrad(const ConvDims& d, T* dw, const T* dy, const T* x) {
  const I64 O = d.out_ch, I = d.in_ch, K = d.taps;
  T* acc = workspace<T>(1, K * O * I);
  std::fill(acc, acc + K * O * I, T(0));
  for (I64 b = 0; b < d.batch; ++b) {
    for (I64 k = 0; k < K; ++k) {
      const TapRange r = tap_range(d, k);
      if (r.hi <= r.lo) continue;
      // C[o, i] += A'[o, t] = dy[b, o, t] times B'[t, i] = x[b, i, t·s + k − p].
      gemm_strided(int(O), int(I), int(r.hi - r.lo), T(1), dy + b * O * d.out_len + r.lo, d.out_len, 1,
                   x + b * I * d.in_len + r.lo * d.stride + k - d.padding, d.stride, d.in_len, T(1), acc + k * O * I, I,
                   1);
    }
  }
  for (I64 o = 0; o < O; ++o)
    for (I64 i = 0; i < I; ++i)
      for (I64 k = 0; k < K; ++k) dw[(o * I + i) * K + k] += acc[(k * O + o) * I + i];
}

template <class T>
void init_bias(View<T> out, In<T> bias, const char* op) {
  const I64 B = out.shape[0], C = out.shape[1], L = out.shape[2];
  if (bias.data == nullptr) {
    std::fill(out.data, out.data + out.numel(), T(0));
    return;
  }
  check_shapes(bias.shape == Shape{C}, op, "bias must be (out channels) (bias, out)", bias.shape, out.shape);
  for (I64 b = 0; b < B; ++b)
    for (I64 c = 0; c < C; ++c) std::fill(out.data + (b * C + c) * L, out.data + (b * C + c + 1) * L, bias.data[c]);
}

template <class T>
void bias_grad(View<T> dbias, In<T> dout) {
  const I64 B = dout.shape[0], C = dout.shape[1], L = dout.shape[2];
  check_shapes(dbias.shape == Shape{C}, "conv backward", "dbias must be (out channels) (dbias, dout)", dbias.shape,
               dout.shape);
  for (I64 b = 0; b < B; ++b)
    for (I64 c = 0; c < C; ++c) {
      const T* p = dout.data + (b * C + c) * L;
      T s = 0;
      for (I64 t = 0; t < L; ++t) s += p[t];
      dbias.data[c] += s;
    }
}

// Validates a conv1d-shaped problem: x (B, I, Lx), w (O, I, K), y (B, O, Ly) with Ly = conv1d_out_length(Lx).
ConvDims conv_dims(const Shape& y, const Shape& x, const Shape& w, int stride, int padding, const char* op) {
  core::check(stride >= 1 && padding >= 0, "conv: stride must be ≥ 1 and padding ≥ 0");
  check_shapes(x.rank == 3 && w.rank == 3, op, "x must be (B, C, L) and w rank 3 (x, w)", x, w);
  check_shapes(x[1] == w[1], op, "input channels of x and w differ (x, w)", x, w);
  const I64 ly = conv1d_out_length(x[2], w[2], stride, padding);
  check_shapes(ly >= 1, op, "kernel longer than the padded input (x, w)", x, w);
  check_shapes(y == Shape{x[0], w[0], ly}, op, "output must be (B, out channels, out length) (out, x)", y, x);
  return {x[0], w[0], w[1], w[2], x[2], ly, stride, padding};
}

}  // namespace

I64 conv1d_out_length(I64 length, I64 kernel, int stride, int padding) {
  core::check(stride >= 1, "conv1d_out_length: stride must be ≥ 1");
  const I64 span = length + 2 * I64(padding) - kernel;
  return span < 0 ? 0 : span / stride + 1;
}

I64 conv_transpose1d_out_length(I64 length, I64 kernel, int stride, int padding) {
  return (length - 1) * stride - 2 * I64(padding) + kernel;
}

template <class T>
void conv1d_forward(View<T> out, In<T> x, In<T> w, In<T> bias, int stride, int padding) {
  const ConvDims d = conv_dims(out.shape, x.shape, w.shape, stride, padding, "conv1d_forward");
  init_bias(out, bias, "conv1d_forward");
  conv_gather(d, out.data, x.data, w.data);
}

template <class T>
void conv1d_backward(View<T> dx, View<T> dw, View<T> dbias, In<T> dout, In<T> x, In<T> w, int stride, int padding) {
  const ConvDims d = conv_dims(dout.shape, x.shape, w.shape, stride, padding, "conv1d_backward");
  if (dbias.data != nullptr) bias_grad<T>(dbias, dout);
  if (dx.data != nullptr) {
    check_shapes(dx.shape == x.shape, "conv1d_backward", "dx and x differ", dx.shape, x.shape);
    conv_scatter(d, dx.data, dout.data, w.data);
  }
  if (dw.data != nullptr) {
    check_shapes(dw.shape == w.shape, "conv1d_backward", "dw and w differ", dw.shape, w.shape);
    conv_wgrad(d, dw.data, dout.data, x.data);
  }
}

// conv_transpose1d(x, w) with w (I_T, O_T, K) is the input gradient of a conv1d whose weight is w
// read as (out = I_T, in = O_T, K), whose output is x and whose input is the transpose's output.
template <class T>
void conv_transpose1d_forward(View<T> out, In<T> x, In<T> w, In<T> bias, int stride, int padding) {
  check_shapes(out.rank() == 3 && x.rank() == 3 && w.rank() == 3 && w.shape[0] == x.shape[1],
               "conv_transpose1d_forward", "x (B, Cin, L) and w (Cin, Cout, K) disagree (x, w)", x.shape, w.shape);
  const I64 lout = conv_transpose1d_out_length(x.shape[2], w.shape[2], stride, padding);
  check_shapes(out.shape == Shape{x.shape[0], w.shape[1], lout}, "conv_transpose1d_forward",
               "output must be (B, Cout, (L−1)·stride − 2·padding + K) (out, x)", out.shape, x.shape);
  const ConvDims d = conv_dims(x.shape, out.shape, w.shape, stride, padding, "conv_transpose1d_forward");
  init_bias(out, bias, "conv_transpose1d_forward");
  conv_scatter(d, out.data, x.data, w.data);
}

template <class T>
void conv_transpose1d_backward(View<T> dx, View<T> dw, View<T> dbias, In<T> dout, In<T> x, In<T> w, int stride,
                               int padding) {
  const ConvDims d = conv_dims(x.shape, dout.shape, w.shape, stride, padding, "conv_transpose1d_backward");
  if (dbias.data != nullptr) bias_grad<T>(dbias, dout);
  if (dx.data != nullptr) {
    check_shapes(dx.shape == x.shape, "conv_transpose1d_backward", "dx and x differ", dx.shape, x.shape);
    conv_gather(d, dx.data, dout.data, w.data);
  }
  if (dw.data != nullptr) {
    check_shapes(dw.shape == w.shape, "conv_transpose1d_backward", "dw and w differ", dw.shape, w.shape);
    conv_wgrad(d, dw.data, x.data, dout.data);
  }
}

#define MIMIC_TENSOR_CONV(T)                                                                  \
  template void conv1d_forward<T>(View<T>, In<T>, In<T>, In<T>, int, int);                    \
  template void conv1d_backward<T>(View<T>, View<T>, View<T>, In<T>, In<T>, In<T>, int, int); \
  template void conv_transpose1d_forward<T>(View<T>, In<T>, In<T>, In<T>, int, int);          \
  template void conv_transpose1d_backward<T>(View<T>, View<T>, View<T>, In<T>, In<T>, In<T>, int, int);

MIMIC_TENSOR_CONV(float)
MIMIC_TENSOR_CONV(double)

}  // namespace mimic::tensor
