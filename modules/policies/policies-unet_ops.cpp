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

// Channels-last elementwise and normalisation kernels of the U-Net (GroupNorm, Mish, FiLM); the
// GEMM-based layers are in policies-unet_conv.cpp.
namespace mimic::policies::unet_ops {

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

}  // namespace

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

// Up to kMaxC channels a sample is normalised row by row: per-channel sums over its rows (a
// contiguous, vectorised loop over all channels), folded per group in channel order, then one
// pass with per-channel mean, scale and shift. Wider layers take the per-group loops below.
constexpr int kMaxC = 2048;

template <class T>
void gn_fwd_rows(T* y, T* mean, T* rstd, const T* x, const T* gamma, const T* beta, int batch, int len, int c, int g,
                 T* act, bool act_add) {
  const int cg = c / g;
  const T inv_n = T(1) / static_cast<T>(cg * len);
  alignas(64) T s[kMaxC], mu_c[kMaxC], sc[kMaxC];
  for (int b = 0; b < batch; ++b) {
    const T* xb = x + static_cast<std::size_t>(b) * len * c;
    std::fill(s, s + c, T(0));
    for (int t = 0; t < len; ++t)
      for (int j = 0; j < c; ++j) s[j] += xb[static_cast<std::size_t>(t) * c + j];
    for (int gi = 0; gi < g; ++gi) {
      T tot = 0;
      for (int j = 0; j < cg; ++j) tot += s[gi * cg + j];
      for (int j = 0; j < cg; ++j) mu_c[gi * cg + j] = tot * inv_n;
    }
    // Two passes (mean, then centred squares) keep the biased variance accurate in float.
    std::fill(s, s + c, T(0));
    for (int t = 0; t < len; ++t)
      for (int j = 0; j < c; ++j) {
        const T d = xb[static_cast<std::size_t>(t) * c + j] - mu_c[j];
        s[j] += d * d;
      }
    for (int gi = 0; gi < g; ++gi) {
      T tot = 0;
      for (int j = 0; j < cg; ++j) tot += s[gi * cg + j];
      const T r = T(1) / std::sqrt(tot * inv_n + T(1e-5));
      mean[b * g + gi] = mu_c[gi * cg];
      rstd[b * g + gi] = r;
      for (int j = 0; j < cg; ++j) sc[gi * cg + j] = r * gamma[gi * cg + j];
    }
    for (int t = 0; t < len; ++t) {
      const std::size_t o = (static_cast<std::size_t>(b) * len + t) * c;
      if (act == nullptr) {
        for (int j = 0; j < c; ++j) y[o + j] = (x[o + j] - mu_c[j]) * sc[j] + beta[j];
      } else if (act_add) {
        for (int j = 0; j < c; ++j) {
          const T v = (x[o + j] - mu_c[j]) * sc[j] + beta[j];
          y[o + j] = v;
          act[o + j] += mish1(v);
        }
      } else {
        for (int j = 0; j < c; ++j) {
          const T v = (x[o + j] - mu_c[j]) * sc[j] + beta[j];
          y[o + j] = v;
          act[o + j] = mish1(v);
        }
      }
    }
  }
}

template <class T>
void gn_bwd_rows(T* dx, T* dgamma, T* dbeta, const T* dy, const T* x, const T* mean, const T* rstd, const T* gamma,
                 int batch, int len, int c, int g, bool overwrite) {
  const int cg = c / g;
  const T inv_n = T(1) / static_cast<T>(cg * len);
  alignas(64) T mu_c[kMaxC], r_c[kMaxC], sd[kMaxC], sdx[kMaxC];
  for (int b = 0; b < batch; ++b) {
    const std::size_t base = static_cast<std::size_t>(b) * len * c;
    for (int gi = 0; gi < g; ++gi)
      for (int j = 0; j < cg; ++j) {
        mu_c[gi * cg + j] = mean[b * g + gi];
        r_c[gi * cg + j] = rstd[b * g + gi];
      }
    std::fill(sd, sd + c, T(0));
    std::fill(sdx, sdx + c, T(0));
    // Per channel Σ_t dy and Σ_t dy·x̂: dβ, dγ, and (weighted by γ) the group sums of dx̂ = dy·γ.
    for (int t = 0; t < len; ++t) {
      const std::size_t o = base + static_cast<std::size_t>(t) * c;
      for (int j = 0; j < c; ++j) {
        const T d = dy[o + j];
        sd[j] += d;
        sdx[j] += d * ((x[o + j] - mu_c[j]) * r_c[j]);
      }
    }
    for (int j = 0; j < c; ++j) {
      dbeta[j] += sd[j];
      dgamma[j] += sdx[j];
    }
    if (dx == nullptr) continue;
    for (int gi = 0; gi < g; ++gi) {
      T sum_d = 0, sum_dx = 0;
      for (int j = gi * cg; j < (gi + 1) * cg; ++j) {
        sum_d += gamma[j] * sd[j];
        sum_dx += gamma[j] * sdx[j];
      }
      for (int j = gi * cg; j < (gi + 1) * cg; ++j) {  // the sums become per-channel means
        sd[j] = sum_d * inv_n;
        sdx[j] = sum_dx * inv_n;
      }
    }
    for (int t = 0; t < len; ++t) {
      const std::size_t o = base + static_cast<std::size_t>(t) * c;
      if (overwrite) {
        for (int j = 0; j < c; ++j)
          dx[o + j] = r_c[j] * (dy[o + j] * gamma[j] - sd[j] - (x[o + j] - mu_c[j]) * r_c[j] * sdx[j]);
      } else {
        for (int j = 0; j < c; ++j)
          dx[o + j] += r_c[j] * (dy[o + j] * gamma[j] - sd[j] - (x[o + j] - mu_c[j]) * r_c[j] * sdx[j]);
      }
    }
  }
}

template <class T>
void gn_fwd(T* y, T* mean, T* rstd, const T* x, const T* gamma, const T* beta, int batch, int len, int c, int g, T* act,
            bool act_add) {
  if (c <= kMaxC) {
    gn_fwd_rows(y, mean, rstd, x, gamma, beta, batch, len, c, g, act, act_add);
    return;
  }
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
  if (c <= kMaxC) {
    gn_bwd_rows(dx, dgamma, dbeta, dy, x, mean, rstd, gamma, batch, len, c, g, overwrite);
    return;
  }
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

#define MIMIC_UNET_OPS(T)                                                                                          \
  template void gn_fwd<T>(T*, T*, T*, const T*, const T*, const T*, int, int, int, int, T*, bool);                 \
  template void gn_bwd<T>(T*, T*, T*, const T*, const T*, const T*, const T*, const T*, int, int, int, int, bool); \
  template void film_fwd<T>(T*, const T*, const T*, int, int, int);                                                \
  template void film_mish_bwd<T>(T*, T*, const T*, const T*, const T*, const T*, int, int, int);                   \
  template void mish_fwd<T>(T*, const T*, std::size_t);                                                            \
  template void mish_bwd<T>(T*, const T*, const T*, std::size_t);
MIMIC_UNET_OPS(float)
MIMIC_UNET_OPS(double)
#undef MIMIC_UNET_OPS

}  // namespace mimic::policies::unet_ops
