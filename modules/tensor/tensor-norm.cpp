module;
#include <cmath>
#include <cstdint>
module mimic.tensor;

import mimic.core;

// GroupNorm as in torch.nn.functional.group_norm: biased variance, eps inside the square root,
// per-channel affine after normalisation. The variance is computed in two passes (mean first)
// because E[x²] − E[x]² cancels badly in float32 when |mean| ≫ std.

namespace mimic::tensor {
namespace {

using I64 = std::int64_t;

struct GroupDims {
  I64 batch, channels, spatial, groups, per_group;  // per_group = channels / groups
};

GroupDims group_dims(const Shape& x, int groups, const char* op) {
  check_shapes(x.rank >= 2, op, "x must be (B, C) or (B, C, L) (x, x)", x, x);
  core::check(groups >= 1 && x[1] % groups == 0, "group_norm: groups must divide the channel count");
  return {x[0], x[1], x.inner(1), groups, x[1] / groups};
}

}  // namespace

template <class T>
void group_norm_forward(View<T> out, View<T> mean, View<T> rstd, In<T> x, In<T> gamma, In<T> beta, int groups, T eps) {
  const GroupDims d = group_dims(x.shape, groups, "group_norm_forward");
  check_shapes(out.shape == x.shape, "group_norm_forward", "out and x differ", out.shape, x.shape);
  check_shapes(mean.shape == Shape{d.batch, d.groups} && rstd.shape == mean.shape, "group_norm_forward",
               "mean and rstd must be (B, groups) (mean, x)", mean.shape, x.shape);
  if (gamma.data != nullptr)
    check_shapes(gamma.shape == Shape{d.channels}, "group_norm_forward", "gamma must be (C) (gamma, x)", gamma.shape,
                 x.shape);
  if (beta.data != nullptr)
    check_shapes(beta.shape == Shape{d.channels}, "group_norm_forward", "beta must be (C) (beta, x)", beta.shape,
                 x.shape);
  const I64 n = d.per_group * d.spatial;
  for (I64 b = 0; b < d.batch; ++b) {
    for (I64 g = 0; g < d.groups; ++g) {
      const I64 c0 = g * d.per_group;
      const T* xp = x.data + (b * d.channels + c0) * d.spatial;
      T s = 0;
      for (I64 i = 0; i < n; ++i) s += xp[i];
      const T mu = s / T(n);
      T v = 0;
      for (I64 i = 0; i < n; ++i) v += (xp[i] - mu) * (xp[i] - mu);
      const T r = T(1) / std::sqrt(v / T(n) + eps);
      mean.data[b * d.groups + g] = mu;
      rstd.data[b * d.groups + g] = r;
      T* op = out.data + (b * d.channels + c0) * d.spatial;
      for (I64 c = 0; c < d.per_group; ++c) {
        const T ga = gamma.data ? gamma.data[c0 + c] : T(1), be = beta.data ? beta.data[c0 + c] : T(0);
        const T scale = r * ga, shift = be - mu * r * ga;
        for (I64 l = 0; l < d.spatial; ++l) op[c * d.spatial + l] = xp[c * d.spatial + l] * scale + shift;
      }
    }
  }
}

template <class T>
void group_norm_backward(View<T> dx, View<T> dgamma, View<T> dbeta, In<T> dout, In<T> x, In<T> mean, In<T> rstd,
                         In<T> gamma, int groups) {
  const GroupDims d = group_dims(x.shape, groups, "group_norm_backward");
  check_shapes(dout.shape == x.shape, "group_norm_backward", "dout and x differ", dout.shape, x.shape);
  check_shapes(mean.shape == Shape{d.batch, d.groups} && rstd.shape == mean.shape, "group_norm_backward",
               "mean and rstd must be (B, groups) (mean, x)", mean.shape, x.shape);
  if (dx.data != nullptr)
    check_shapes(dx.shape == x.shape, "group_norm_backward", "dx and x differ", dx.shape, x.shape);
  if (dgamma.data != nullptr)
    check_shapes(dgamma.shape == Shape{d.channels}, "group_norm_backward", "dgamma must be (C) (dgamma, x)",
                 dgamma.shape, x.shape);
  if (dbeta.data != nullptr)
    check_shapes(dbeta.shape == Shape{d.channels}, "group_norm_backward", "dbeta must be (C) (dbeta, x)", dbeta.shape,
                 x.shape);
  const I64 n = d.per_group * d.spatial;
  for (I64 b = 0; b < d.batch; ++b) {
    for (I64 g = 0; g < d.groups; ++g) {
      const I64 c0 = g * d.per_group, base = (b * d.channels + c0) * d.spatial;
      const T mu = mean.data[b * d.groups + g], r = rstd.data[b * d.groups + g];
      const T* xp = x.data + base;
      const T* gp = dout.data + base;
      // With x̂ = (x − μ)·rstd and g = dout·γ: dx = rstd·(g − mean(g) − x̂·mean(g·x̂)).
      T sum_g = 0, sum_gx = 0;
      for (I64 c = 0; c < d.per_group; ++c) {
        const T ga = gamma.data ? gamma.data[c0 + c] : T(1);
        T db = 0, dg = 0;
        for (I64 l = 0; l < d.spatial; ++l) {
          const I64 i = c * d.spatial + l;
          const T xh = (xp[i] - mu) * r;
          db += gp[i];
          dg += gp[i] * xh;
        }
        if (dbeta.data) dbeta.data[c0 + c] += db;
        if (dgamma.data) dgamma.data[c0 + c] += dg;
        sum_g += ga * db;
        sum_gx += ga * dg;
      }
      if (dx.data == nullptr) continue;
      const T mg = sum_g / T(n), mgx = sum_gx / T(n);
      T* dp = dx.data + base;
      for (I64 c = 0; c < d.per_group; ++c) {
        const T ga = gamma.data ? gamma.data[c0 + c] : T(1);
        for (I64 l = 0; l < d.spatial; ++l) {
          const I64 i = c * d.spatial + l;
          const T xh = (xp[i] - mu) * r;
          dp[i] += r * (gp[i] * ga - mg - xh * mgx);
        }
      }
    }
  }
}

template void group_norm_forward<float>(View<float>, View<float>, View<float>, In<float>, In<float>, In<float>, int,
                                        float);
template void group_norm_forward<double>(View<double>, View<double>, View<double>, In<double>, In<double>, In<double>,
                                         int, double);
template void group_norm_backward<float>(View<float>, View<float>, View<float>, In<float>, In<float>, In<float>,
                                         In<float>, In<float>, int);
template void group_norm_backward<double>(View<double>, View<double>, View<double>, In<double>, In<double>, In<double>,
                                          In<double>, In<double>, int);

}  // namespace mimic::tensor
