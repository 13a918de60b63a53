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

}  // namespace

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
                 x + static_cast<std::ptrdiff_t>(t - p + r.j0) * cin, len * cin, dout + static_cast<std::size_t>(t) * cout,
                 len * cout, T(1), dwk + static_cast<std::size_t>(r.j0) * cin * cout, cout);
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

#define MIMIC_UNET_CONV(T)                                                                                  \
  template void same_conv_fwd<T>(T*, const T*, const T*, const T*, int, int, int, int, int, T*);          \
  template void same_conv_bwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int, int, int, T*, T*, bool);
MIMIC_UNET_CONV(float)
MIMIC_UNET_CONV(double)
#undef MIMIC_UNET_CONV

}  // namespace mimic::policies::unet_ops
