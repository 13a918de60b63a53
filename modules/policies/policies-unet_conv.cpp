module;
#include <algorithm>
#include <cstddef>
module mimic.policies;
import mimic.tensor;

// The stride-1 "same" convolutions of the residual blocks (odd k, padding k/2) without im2col and
// without multiplying the zero padding. In the channels-last buffer (B, L, C) the k input rows an
// output row (b, t) reads, x[b, t−p .. t+p, :], are contiguous: with the weight repacked tap-major,
// Wt[(j·cin + ci), co] = w[co, ci, j], the im2col row of (b, t) IS that stretch of x. For one output
// position t the rows of all B samples lie L·cin apart, and the taps whose input falls into the
// padding are the same for all of them, so out[:, t, :] is one GEMM over exactly the valid taps:
// no zeros are multiplied (30 % of the work at L = 4, k = 5) and nothing is copied. The weight
// gradient and the input gradient (a convolution of dout with the flipped kernel) split the same
// way. Every sum runs in a fixed order, so results are bitwise reproducible.
// The other convolutions (strided, 1 x 1, transposed) and Linear use the im2col form: the matrix
// A (B·Lout, cin·k) has column ci·k + j, PyTorch's (cout, cin, k) weight layout, so the weights
// serve as Wᵀ in the forward pass and dW = doutᵀ·A needs no repacking.
namespace mimic::policies::unet_ops {

using tensor::Trans;

namespace {

struct Taps {
  int j0, j1;  // valid taps [j0, j1) of output position t
};

inline Taps taps(int t, int len, int k) {
  const int p = k / 2;
  return {std::max(0, p - t), std::min(k, len + p - t)};
}

// y[b, t, :] (+)= Σ_j x[b, t − p + j, :] · wt[j] over the valid taps, wt (k·ci x co) tap-major.
// bias (co) or null is added to each position's rows right after its GEMM, while they are in cache.
template <class T>
void tap_gemm(T* y, const T* x, const T* wt, int batch, int len, int ci, int co, int k, T beta, const T* bias) {
  const int p = k / 2;
  for (int t = 0; t < len; ++t) {
    const Taps r = taps(t, len, k);
    const T* a = x + static_cast<std::ptrdiff_t>(t - p + r.j0) * ci;
    tensor::gemm(Trans::no, Trans::no, batch, co, (r.j1 - r.j0) * ci, T(1), a, len * ci,
                 wt + static_cast<std::size_t>(r.j0) * ci * co, co, beta, y + static_cast<std::size_t>(t) * co,
                 len * co);
    if (bias == nullptr) continue;
    for (int b = 0; b < batch; ++b) {
      T* row = y + (static_cast<std::size_t>(b) * len + t) * co;
      for (int j = 0; j < co; ++j) row[j] += bias[j];
    }
  }
}

template <class T>
void im2col(T* a, const T* x, int batch, int len, int cin, int k, int stride, int pad, int lout) {
  const int cols = cin * k;
  for (int b = 0; b < batch; ++b) {
    const T* xb = x + static_cast<std::size_t>(b) * len * cin;
    for (int t = 0; t < lout; ++t) {
      T* row = a + (static_cast<std::size_t>(b) * lout + t) * cols;
      const int s0 = t * stride - pad;
      for (int j = 0; j < k; ++j) {
        const int s = s0 + j;
        if (s < 0 || s >= len) {
          for (int ci = 0; ci < cin; ++ci) row[ci * k + j] = T(0);
        } else {
          const T* src = xb + static_cast<std::size_t>(s) * cin;
          for (int ci = 0; ci < cin; ++ci) row[ci * k + j] = src[ci];
        }
      }
    }
  }
}

template <class T>
void col2im_add(T* dx, const T* da, int batch, int len, int cin, int k, int stride, int pad, int lout) {
  const int cols = cin * k;
  for (int b = 0; b < batch; ++b) {
    T* xb = dx + static_cast<std::size_t>(b) * len * cin;
    for (int t = 0; t < lout; ++t) {
      const T* row = da + (static_cast<std::size_t>(b) * lout + t) * cols;
      const int s0 = t * stride - pad;
      for (int j = 0; j < k; ++j) {
        const int s = s0 + j;
        if (s < 0 || s >= len) continue;
        T* dst = xb + static_cast<std::size_t>(s) * cin;
        for (int ci = 0; ci < cin; ++ci) dst[ci] += row[ci * k + j];
      }
    }
  }
}

template <class T>
void add_bias_rows(T* out, const T* b, std::size_t rows, int n) {
  if (b == nullptr) return;
  for (std::size_t r = 0; r < rows; ++r)
    for (int j = 0; j < n; ++j) out[r * n + j] += b[j];
}

template <class T>
void col_sums_add(T* db, const T* d, std::size_t rows, int n) {
  if (db == nullptr) return;
  for (std::size_t r = 0; r < rows; ++r)
    for (int j = 0; j < n; ++j) db[j] += d[r * n + j];
}

}  // namespace

template <class T>
void linear_fwd(T* out, const T* x, const T* w, const T* b, int n, int in, int out_dim) {
  tensor::gemm(Trans::no, Trans::yes, n, out_dim, in, T(1), x, in, w, in, T(0), out, out_dim);
  add_bias_rows(out, b, static_cast<std::size_t>(n), out_dim);
}

template <class T>
void linear_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int n, int in, int out_dim) {
  tensor::gemm(Trans::yes, Trans::no, out_dim, in, n, T(1), dout, out_dim, x, in, T(1), dw, in);
  col_sums_add(db, dout, static_cast<std::size_t>(n), out_dim);
  if (dx != nullptr) tensor::gemm(Trans::no, Trans::no, n, in, out_dim, T(1), dout, out_dim, w, in, T(1), dx, in);
}

int conv_out_len(int len, int k, int stride, int pad) { return (len + 2 * pad - k) / stride + 1; }

template <class T>
void conv_fwd(T* out, const T* x, const T* w, const T* b, int batch, int len, int cin, int cout, int k, int stride,
              int pad, T* scratch) {
  const int lout = conv_out_len(len, k, stride, pad);
  const int m = batch * lout, kk = cin * k;
  const T* a = x;
  if (!(k == 1 && stride == 1 && pad == 0)) {
    im2col(scratch, x, batch, len, cin, k, stride, pad, lout);
    a = scratch;
  }
  tensor::gemm(Trans::no, Trans::yes, m, cout, kk, T(1), a, kk, w, kk, T(0), out, cout);
  add_bias_rows(out, b, static_cast<std::size_t>(m), cout);
}

template <class T>
void conv_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int batch, int len, int cin, int cout, int k,
              int stride, int pad, T* scratch_a, T* scratch_da) {
  const int lout = conv_out_len(len, k, stride, pad);
  const int m = batch * lout, kk = cin * k;
  const bool direct = k == 1 && stride == 1 && pad == 0;
  const T* a = x;
  if (!direct) {
    im2col(scratch_a, x, batch, len, cin, k, stride, pad, lout);
    a = scratch_a;
  }
  tensor::gemm(Trans::yes, Trans::no, cout, kk, m, T(1), dout, cout, a, kk, T(1), dw, kk);
  col_sums_add(db, dout, static_cast<std::size_t>(m), cout);
  if (dx == nullptr) return;
  if (direct) {
    tensor::gemm(Trans::no, Trans::no, m, kk, cout, T(1), dout, cout, w, kk, T(1), dx, kk);
  } else {
    tensor::gemm(Trans::no, Trans::no, m, kk, cout, T(1), dout, cout, w, kk, T(0), scratch_da, kk);
    col2im_add(dx, scratch_da, batch, len, cin, k, stride, pad, lout);
  }
}

template <class T>
void convt_fwd(T* out, const T* x, const T* w, const T* b, int batch, int len, int cin, int cout, int k, int stride,
               int pad, T* scratch) {
  // Y (B·L, cout·k) = X · W, then every input position scatters its k taps: out[t·s − p + j] += Y[t, co, j].
  const int lout = (len - 1) * stride - 2 * pad + k, m = batch * len, nk = cout * k;
  tensor::gemm(Trans::no, Trans::no, m, nk, cin, T(1), x, cin, w, nk, T(0), scratch, nk);
  for (int bb = 0; bb < batch; ++bb) {
    T* ob = out + static_cast<std::size_t>(bb) * lout * cout;
    for (int t = 0; t < lout; ++t)
      for (int co = 0; co < cout; ++co) ob[static_cast<std::size_t>(t) * cout + co] = b ? b[co] : T(0);
    for (int t = 0; t < len; ++t) {
      const T* y = scratch + (static_cast<std::size_t>(bb) * len + t) * nk;
      for (int j = 0; j < k; ++j) {
        const int s = t * stride - pad + j;
        if (s < 0 || s >= lout) continue;
        T* dst = ob + static_cast<std::size_t>(s) * cout;
        for (int co = 0; co < cout; ++co) dst[co] += y[co * k + j];
      }
    }
  }
}

template <class T>
void convt_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int batch, int len, int cin, int cout, int k,
               int stride, int pad, T* scratch) {
  const int lout = (len - 1) * stride - 2 * pad + k, m = batch * len, nk = cout * k;
  // dY[t, co, j] = dout[t·s − p + j, co] (zero outside): the gather that undoes the scatter.
  for (int bb = 0; bb < batch; ++bb) {
    const T* gb = dout + static_cast<std::size_t>(bb) * lout * cout;
    for (int t = 0; t < len; ++t) {
      T* y = scratch + (static_cast<std::size_t>(bb) * len + t) * nk;
      for (int j = 0; j < k; ++j) {
        const int s = t * stride - pad + j;
        for (int co = 0; co < cout; ++co)
          y[co * k + j] = (s < 0 || s >= lout) ? T(0) : gb[static_cast<std::size_t>(s) * cout + co];
      }
    }
  }
  tensor::gemm(Trans::yes, Trans::no, cin, nk, m, T(1), x, cin, scratch, nk, T(1), dw, nk);
  col_sums_add(db, dout, static_cast<std::size_t>(batch) * lout, cout);
  if (dx != nullptr) tensor::gemm(Trans::no, Trans::yes, m, cin, nk, T(1), scratch, nk, w, nk, T(1), dx, cin);
}

template <class T>
void same_conv_fwd(T* out, const T* x, const T* w, const T* b, int batch, int len, int cin, int cout, int k, T* pk) {
  for (int co = 0; co < cout; ++co)
    for (int ci = 0; ci < cin; ++ci) {
      const T* src = w + (static_cast<std::size_t>(co) * cin + ci) * k;
      for (int j = 0; j < k; ++j) pk[(static_cast<std::size_t>(j) * cin + ci) * cout + co] = src[j];
    }
  tap_gemm(out, x, pk, batch, len, cin, cout, k, T(0), b);
}

template <class T>
void same_conv_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int batch, int len, int cin, int cout,
                   int k, T* pk, T* dwk, bool overwrite_dx) {
  const int p = k / 2;
  const std::size_t rows = static_cast<std::size_t>(batch) * len, kc = static_cast<std::size_t>(k) * cin;
  if (db != nullptr)
    for (std::size_t r = 0; r < rows; ++r)
      for (int j = 0; j < cout; ++j) db[j] += dout[r * cout + j];
  // dWt[(j, ci), co] = Σ_t Σ_b x[b, t − p + j, ci]·dout[b, t, co], one GEMM per t over its taps.
  std::fill(dwk, dwk + kc * cout, T(0));
  for (int t = 0; t < len; ++t) {
    const Taps r = taps(t, len, k);
    tensor::gemm(Trans::yes, Trans::no, (r.j1 - r.j0) * cin, cout, batch, T(1),
                 x + static_cast<std::ptrdiff_t>(t - p + r.j0) * cin, len * cin,
                 dout + static_cast<std::size_t>(t) * cout, len * cout, T(1),
                 dwk + static_cast<std::size_t>(r.j0) * cin * cout, cout);
  }
  for (int co = 0; co < cout; ++co)
    for (int ci = 0; ci < cin; ++ci) {
      T* dst = dw + (static_cast<std::size_t>(co) * cin + ci) * k;
      for (int j = 0; j < k; ++j) dst[j] += dwk[(static_cast<std::size_t>(j) * cin + ci) * cout + co];
    }
  if (dx == nullptr) return;
  // dx[b, s, ci] = Σ_j' Σ_co dout[b, s − p + j', co]·w[co, ci, k − 1 − j']: the same convolution of
  // dout with the flipped kernel, packed tap-major as (k·cout x cin).
  for (int co = 0; co < cout; ++co)
    for (int ci = 0; ci < cin; ++ci) {
      const T* src = w + (static_cast<std::size_t>(co) * cin + ci) * k;
      for (int j = 0; j < k; ++j) pk[(static_cast<std::size_t>(k - 1 - j) * cout + co) * cin + ci] = src[j];
    }
  tap_gemm(dx, dout, pk, batch, len, cout, cin, k, overwrite_dx ? T(0) : T(1), static_cast<const T*>(nullptr));
}

#define MIMIC_UNET_CONV(T)                                                                                        \
  template void linear_fwd<T>(T*, const T*, const T*, const T*, int, int, int);                                   \
  template void linear_bwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int);                           \
  template void conv_fwd<T>(T*, const T*, const T*, const T*, int, int, int, int, int, int, int, T*);             \
  template void conv_bwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int, int, int, int, int, T*, T*); \
  template void convt_fwd<T>(T*, const T*, const T*, const T*, int, int, int, int, int, int, int, T*);            \
  template void convt_bwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int, int, int, int, int, T*);    \
  template void same_conv_fwd<T>(T*, const T*, const T*, const T*, int, int, int, int, int, T*);                  \
  template void same_conv_bwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int, int, int, T*, T*, bool);
MIMIC_UNET_CONV(float)
MIMIC_UNET_CONV(double)
#undef MIMIC_UNET_CONV

}  // namespace mimic::policies::unet_ops
