module;
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
module mimic.policies;
import mimic.tensor;

// Channels-last layer kernels of the U-Net. A convolution is one GEMM: the im2col matrix
// A (B·Lout, cin·k) has column ci·k + j, which matches PyTorch's (cout, cin, k) weight layout,
// so the same weights serve as Wᵀ in the forward pass and dW = doutᵀ·A needs no repacking.
namespace mimic::policies::unet_ops {

using tensor::Trans;

namespace {

// exp(x) for x ≤ 0 region and moderate positives, branch-free so the loops vectorise: Cody–Waite
// range reduction and a degree-6 polynomial (relative error ~2e-7 in float, enough for Mish).
inline float fast_exp(float x) {
  x = std::clamp(x, -87.0f, 88.0f);
  const float n = std::nearbyint(x * 1.44269504088896341f);
  const float r = std::fma(n, -0.693145751953125f, std::fma(n, -1.428606765330187e-06f, x));
  float p = 1.0f / 720.0f;
  p = std::fma(p, r, 1.0f / 120.0f);
  p = std::fma(p, r, 1.0f / 24.0f);
  p = std::fma(p, r, 1.0f / 6.0f);
  p = std::fma(p, r, 0.5f);
  p = std::fma(p, r, 1.0f);
  p = std::fma(p, r, 1.0f);
  const std::int32_t bits = (static_cast<std::int32_t>(n) + 127) << 23;
  return p * std::bit_cast<float>(bits);
}
inline double fast_exp(double x) { return std::exp(x); }

// mish(x) = x·tanh(ln(1 + eˣ)) = x·n/(n + 2) with n = eˣ(eˣ + 2); for x > 20 it is x to float precision.
template <class T>
inline T mish1(T x) {
  const T e = fast_exp(std::min(x, T(20)));
  const T n = e * (e + T(2));
  return x > T(20) ? x : x * n / (n + T(2));
}

// mish'(x) = tanh(sp) + x·σ(x)·(1 − tanh²(sp)), sp = softplus(x); with n as above,
// tanh(sp) = n/(n+2), 1 − tanh² = 4(n+1)/(n+2)², σ(x) = e/(1+e).
template <class T>
inline T mish_grad1(T x) {
  const T e = fast_exp(std::min(x, T(20)));
  const T n = e * (e + T(2));
  const T d = n + T(2);
  const T g = n / d + x * (e / (T(1) + e)) * (T(4) * (n + T(1)) / (d * d));
  return x > T(20) ? T(1) : g;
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
void conv_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int batch, int len, int cin, int cout,
              int k, int stride, int pad, T* scratch_a, T* scratch_da) {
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
void convt_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int batch, int len, int cin, int cout,
               int k, int stride, int pad, T* scratch) {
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

// GroupNorm in channels-last: a group is cg adjacent channels of every row t of a sample. Sums over
// a group run as kLanes independent per-channel accumulators (a vectorisable loop; one serial
// float sum would not vectorise) folded in a fixed order at the end, so results stay reproducible.
constexpr int kLanes = 64;

// Σ over t and j < cg of f(t, j) for row pointers row(t) + j.
template <class T, class F>
inline T group_sum(int len, int cg, F f) {
  T total = 0;
  for (int j0 = 0; j0 < cg; j0 += kLanes) {
    const int w = std::min(kLanes, cg - j0);
    T acc[kLanes] = {};
    for (int t = 0; t < len; ++t)
      for (int j = 0; j < w; ++j) acc[j] += f(t, j0 + j);
    for (int j = 0; j < w; ++j) total += acc[j];
  }
  return total;
}

template <class T>
void gn_fwd(T* y, T* mean, T* rstd, const T* x, const T* gamma, const T* beta, int batch, int len, int c, int g,
            T* act, bool act_add) {
  const int cg = c / g;
  const T inv_n = T(1) / static_cast<T>(cg * len);
  for (int b = 0; b < batch; ++b) {
    const std::size_t base = static_cast<std::size_t>(b) * len * c;
    for (int gi = 0; gi < g; ++gi) {
      const T* xg = x + base + gi * cg;
      const T mu = group_sum<T>(len, cg, [&](int t, int j) { return xg[static_cast<std::size_t>(t) * c + j]; }) * inv_n;
      // Two passes (mean, then centred squares) keep the biased variance accurate in float.
      const T ss = group_sum<T>(len, cg, [&](int t, int j) {
        const T d = xg[static_cast<std::size_t>(t) * c + j] - mu;
        return d * d;
      });
      const T r = T(1) / std::sqrt(ss * inv_n + T(1e-5));
      mean[b * g + gi] = mu;
      rstd[b * g + gi] = r;
      const T* ga = gamma + gi * cg;
      const T* be = beta + gi * cg;
      for (int t = 0; t < len; ++t) {
        const std::size_t o = base + static_cast<std::size_t>(t) * c + gi * cg;
        if (act == nullptr) {
          for (int j = 0; j < cg; ++j) y[o + j] = (x[o + j] - mu) * r * ga[j] + be[j];
        } else if (act_add) {
          for (int j = 0; j < cg; ++j) {
            const T v = (x[o + j] - mu) * r * ga[j] + be[j];
            y[o + j] = v;
            act[o + j] += mish1(v);
          }
        } else {
          for (int j = 0; j < cg; ++j) {
            const T v = (x[o + j] - mu) * r * ga[j] + be[j];
            y[o + j] = v;
            act[o + j] = mish1(v);
          }
        }
      }
    }
  }
}

template <class T>
void gn_bwd(T* dx, T* dgamma, T* dbeta, const T* dy, const T* x, const T* mean, const T* rstd, const T* gamma,
            int batch, int len, int c, int g, bool overwrite) {
  const int cg = c / g;
  const T inv_n = T(1) / static_cast<T>(cg * len);
  for (int b = 0; b < batch; ++b) {
    const std::size_t base = static_cast<std::size_t>(b) * len * c;
    for (int gi = 0; gi < g; ++gi) {
      const T mu = mean[b * g + gi], r = rstd[b * g + gi];
      const T* xg = x + base + gi * cg;
      const T* dg = dy + base + gi * cg;
      // One pass: per channel Σ_t dy and Σ_t dy·x̂ of this sample, which give dβ, dγ and (weighted
      // by γ) the group sums Σ dx̂ and Σ dx̂·x̂, dx̂ = dy·γ.
      T sum_d = 0, sum_dx = 0;
      for (int j0 = 0; j0 < cg; j0 += kLanes) {
        const int w = std::min(kLanes, cg - j0);
        T sd[kLanes] = {}, sdx[kLanes] = {};
        for (int t = 0; t < len; ++t) {
          const std::size_t o = static_cast<std::size_t>(t) * c + j0;
          for (int j = 0; j < w; ++j) {
            const T d = dg[o + j];
            sd[j] += d;
            sdx[j] += d * ((xg[o + j] - mu) * r);
          }
        }
        const int c0 = gi * cg + j0;
        for (int j = 0; j < w; ++j) {
          dbeta[c0 + j] += sd[j];
          dgamma[c0 + j] += sdx[j];
          sum_d += gamma[c0 + j] * sd[j];
          sum_dx += gamma[c0 + j] * sdx[j];
        }
      }
      if (dx == nullptr) continue;
      const T md = sum_d * inv_n, mdx = sum_dx * inv_n;
      const T* ga = gamma + gi * cg;
      T* dxg = dx + base + gi * cg;
      for (int t = 0; t < len; ++t) {
        const std::size_t o = static_cast<std::size_t>(t) * c;
        if (overwrite) {
          for (int j = 0; j < cg; ++j) dxg[o + j] = r * (dg[o + j] * ga[j] - md - (xg[o + j] - mu) * r * mdx);
        } else {
          for (int j = 0; j < cg; ++j) dxg[o + j] += r * (dg[o + j] * ga[j] - md - (xg[o + j] - mu) * r * mdx);
        }
      }
    }
  }
}

template <class T>
void film_fwd(T* f, const T* a, const T* e, int batch, int len, int c) {
  for (int b = 0; b < batch; ++b) {
    const T* sc = e + static_cast<std::size_t>(b) * 2 * c;
    for (int t = 0; t < len; ++t) {
      const std::size_t o = (static_cast<std::size_t>(b) * len + t) * c;
      for (int j = 0; j < c; ++j) f[o + j] = sc[j] * a[o + j] + sc[c + j];
    }
  }
}

template <class T>
void film_mish_bwd(T* dy, T* de, const T* df, const T* a, const T* y, const T* e, int batch, int len, int c) {
  for (int b = 0; b < batch; ++b) {
    const T* sc = e + static_cast<std::size_t>(b) * 2 * c;
    T* ds = de + static_cast<std::size_t>(b) * 2 * c;
    for (int j = 0; j < 2 * c; ++j) ds[j] = T(0);
    for (int t = 0; t < len; ++t) {
      const std::size_t o = (static_cast<std::size_t>(b) * len + t) * c;
      for (int j = 0; j < c; ++j) {
        const T g = df[o + j];
        ds[j] += g * a[o + j];
        ds[c + j] += g;
        dy[o + j] = g * sc[j] * mish_grad1(y[o + j]);
      }
    }
  }
}

// Elementwise, so in place (dx == dy, y == x) is safe: the pragma lets the vectoriser skip the
// overlap check that would otherwise send the in-place calls down the scalar loop.
// (The float64 instantiation calls std::exp, which does not vectorise: it keeps the plain loop.)
template <class T>
void mish_fwd(T* y, const T* x, std::size_t n) {
  if constexpr (std::is_same_v<T, float>) {
#pragma clang loop vectorize(assume_safety)
    for (std::size_t i = 0; i < n; ++i) y[i] = mish1(x[i]);
  } else {
    for (std::size_t i = 0; i < n; ++i) y[i] = mish1(x[i]);
  }
}

template <class T>
void mish_bwd(T* dx, const T* dy, const T* x, std::size_t n) {
  if constexpr (std::is_same_v<T, float>) {
#pragma clang loop vectorize(assume_safety)
    for (std::size_t i = 0; i < n; ++i) dx[i] = dy[i] * mish_grad1(x[i]);
  } else {
    for (std::size_t i = 0; i < n; ++i) dx[i] = dy[i] * mish_grad1(x[i]);
  }
}

#define MIMIC_UNET_OPS(T)                                                                                        \
  template void linear_fwd<T>(T*, const T*, const T*, const T*, int, int, int);                                  \
  template void linear_bwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int);                          \
  template void conv_fwd<T>(T*, const T*, const T*, const T*, int, int, int, int, int, int, int, T*);            \
  template void conv_bwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int, int, int, int, int, T*, T*); \
  template void convt_fwd<T>(T*, const T*, const T*, const T*, int, int, int, int, int, int, int, T*);           \
  template void convt_bwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int, int, int, int, int, T*);    \
  template void gn_fwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int, int, T*, bool);               \
  template void gn_bwd<T>(T*, T*, T*, const T*, const T*, const T*, const T*, const T*, int, int, int, int, bool); \
  template void film_fwd<T>(T*, const T*, const T*, int, int, int);                                             \
  template void film_mish_bwd<T>(T*, T*, const T*, const T*, const T*, const T*, int, int, int);                \
  template void mish_fwd<T>(T*, const T*, std::size_t);                                                          \
  template void mish_bwd<T>(T*, const T*, const T*, std::size_t);
MIMIC_UNET_OPS(float)
MIMIC_UNET_OPS(double)
#undef MIMIC_UNET_OPS

}  // namespace mimic::policies::unet_ops
