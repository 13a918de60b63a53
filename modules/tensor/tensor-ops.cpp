module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
module mimic.tensor;

import mimic.core;

// Elementwise kernels and reductions. Each op is dispatched once per call (a switch outside the
// loop) so the inner loops are plain and vectorisable; no per-element indirection.

namespace mimic::tensor {
namespace {

using I64 = std::int64_t;

template <class T>
bool broadcasts_to(const Shape& part, const Shape& out) {
  return part == out || out.ends_with(part);
}

// out[i] = f(a[i mod na], b[i mod nb]); na and nb are suffix sizes of n, so the smaller divides the larger.
template <class T, class F>
void apply_binary(View<T> out, In<T> a, In<T> b, F f) {
  const I64 n = out.numel(), na = a.numel(), nb = b.numel();
  if (n == 0) return;
  if (na == n && nb == n) {
    for (I64 i = 0; i < n; ++i) out.data[i] = f(a.data[i], b.data[i]);
    return;
  }
  const I64 inner = std::min(na, nb);
  for (I64 o = 0; o < n; o += inner) {
    const T* ap = a.data + o % na;
    const T* bp = b.data + o % nb;
    T* op = out.data + o;
    for (I64 i = 0; i < inner; ++i) op[i] = f(ap[i], bp[i]);
  }
}

template <class T>
T sigmoid_of(T x) {  // never evaluates exp of a large positive number
  if (x >= T(0)) return T(1) / (T(1) + std::exp(-x));
  const T e = std::exp(x);
  return e / (T(1) + e);
}

template <class T>
T softplus_of(T x) {  // ln(1 + eˣ) = max(x, 0) + ln(1 + e^−|x|): no overflow, no cancellation
  return std::max(x, T(0)) + std::log1p(std::exp(-std::abs(x)));
}

template <class T, class F>
void apply_unary(View<T> out, In<T> x, F f) {
  const I64 n = out.numel();
  for (I64 i = 0; i < n; ++i) out.data[i] = f(x.data[i]);
}

template <class T, class F>
void apply_unary_backward(View<T> dx, In<T> x, In<T> y, In<T> dy, F f) {
  const I64 n = dx.numel();
  for (I64 i = 0; i < n; ++i) dx.data[i] += f(x.data[i], y.data[i], dy.data[i]);
}

// out (outer x inner) = scale·Σ_a x (outer x n x inner) [+ out]. Inner rows are summed in order
// a = 0..n-1 through a stack chunk, so the result is deterministic and no buffer is allocated.
template <class T>
void reduce_axis(View<T> out, In<T> x, int axis, T scale, bool accumulate, const char* op) {
  const int ax = x.shape.axis_index(axis);
  check_shapes(out.shape == x.shape.without(ax) || out.shape == x.shape.with(ax, 1), op,
               "out must be x without the axis (or with it set to 1)", out.shape, x.shape);
  const I64 outer = x.shape.outer(ax), n = x.shape[ax], inner = x.shape.inner(ax);
  if (inner == 1) {
    for (I64 o = 0; o < outer; ++o) {
      const T* xp = x.data + o * n;
      T s = 0;
      for (I64 a = 0; a < n; ++a) s += xp[a];
      out.data[o] = accumulate ? out.data[o] + scale * s : scale * s;
    }
    return;
  }
  constexpr I64 kChunk = 512;
  T tmp[kChunk];
  for (I64 o = 0; o < outer; ++o) {
    for (I64 i0 = 0; i0 < inner; i0 += kChunk) {
      const I64 len = std::min(kChunk, inner - i0);
      std::fill(tmp, tmp + len, T(0));
      for (I64 a = 0; a < n; ++a) {
        const T* xp = x.data + (o * n + a) * inner + i0;
        for (I64 i = 0; i < len; ++i) tmp[i] += xp[i];
      }
      T* dst = out.data + o * inner + i0;
      if (accumulate) {
        for (I64 i = 0; i < len; ++i) dst[i] += scale * tmp[i];
      } else {
        for (I64 i = 0; i < len; ++i) dst[i] = scale * tmp[i];
      }
    }
  }
}

}  // namespace

template <class T>
void binary(Binary op, View<T> out, In<T> a, In<T> b) {
  check_shapes(broadcasts_to<T>(a.shape, out.shape), "binary", "a does not broadcast to out", a.shape, out.shape);
  check_shapes(broadcasts_to<T>(b.shape, out.shape), "binary", "b does not broadcast to out", b.shape, out.shape);
  switch (op) {
    case Binary::add:
      return apply_binary(out, a, b, [](T u, T v) { return u + v; });
    case Binary::sub:
      return apply_binary(out, a, b, [](T u, T v) { return u - v; });
    case Binary::mul:
      return apply_binary(out, a, b, [](T u, T v) { return u * v; });
    case Binary::div:
      return apply_binary(out, a, b, [](T u, T v) { return u / v; });
    case Binary::max:
      return apply_binary(out, a, b, [](T u, T v) { return u > v ? u : v; });
    case Binary::min:
      return apply_binary(out, a, b, [](T u, T v) { return u < v ? u : v; });
  }
}

template <class T>
void add(View<T> out, In<T> a, In<T> b) {
  binary<T>(Binary::add, out, a, b);
}
template <class T>
void sub(View<T> out, In<T> a, In<T> b) {
  binary<T>(Binary::sub, out, a, b);
}
template <class T>
void mul(View<T> out, In<T> a, In<T> b) {
  binary<T>(Binary::mul, out, a, b);
}
template <class T>
void div(View<T> out, In<T> a, In<T> b) {
  binary<T>(Binary::div, out, a, b);
}

template <class T>
void unary(Unary op, View<T> out, In<T> x) {
  check_shapes(out.shape == x.shape, "unary", "out and x differ", out.shape, x.shape);
  switch (op) {
    case Unary::neg:
      return apply_unary(out, x, [](T v) { return -v; });
    case Unary::exp:
      return apply_unary(out, x, [](T v) { return std::exp(v); });
    case Unary::log:
      return apply_unary(out, x, [](T v) { return std::log(v); });
    case Unary::tanh:
      return apply_unary(out, x, [](T v) { return std::tanh(v); });
    case Unary::relu:
      return apply_unary(out, x, [](T v) { return v > T(0) ? v : T(0); });
    case Unary::sigmoid:
      return apply_unary(out, x, [](T v) { return sigmoid_of(v); });
    case Unary::softplus:
      return apply_unary(out, x, [](T v) { return softplus_of(v); });
    case Unary::mish:
      return apply_unary(out, x, [](T v) { return v * std::tanh(softplus_of(v)); });
    case Unary::square:
      return apply_unary(out, x, [](T v) { return v * v; });
    case Unary::sqrt:
      return apply_unary(out, x, [](T v) { return std::sqrt(v); });
    case Unary::abs:
      return apply_unary(out, x, [](T v) { return std::abs(v); });
  }
}

template <class T>
void unary_backward(Unary op, View<T> dx, In<T> x, In<T> y, In<T> dy) {
  check_shapes(dx.shape == x.shape, "unary_backward", "dx and x differ", dx.shape, x.shape);
  check_shapes(dy.shape == x.shape, "unary_backward", "dy and x differ", dy.shape, x.shape);
  check_shapes(y.shape == x.shape, "unary_backward", "y and x differ", y.shape, x.shape);
  switch (op) {
    case Unary::neg:
      return apply_unary_backward(dx, x, y, dy, [](T, T, T g) { return -g; });
    case Unary::exp:
      return apply_unary_backward(dx, x, y, dy, [](T, T v, T g) { return g * v; });
    case Unary::log:
      return apply_unary_backward(dx, x, y, dy, [](T u, T, T g) { return g / u; });
    case Unary::tanh:
      return apply_unary_backward(dx, x, y, dy, [](T, T v, T g) { return g * (T(1) - v * v); });
    case Unary::relu:
      return apply_unary_backward(dx, x, y, dy, [](T u, T, T g) { return u > T(0) ? g : T(0); });
    case Unary::sigmoid:
      return apply_unary_backward(dx, x, y, dy, [](T, T v, T g) { return g * v * (T(1) - v); });
    case Unary::softplus:
      return apply_unary_backward(dx, x, y, dy, [](T u, T, T g) { return g * sigmoid_of(u); });
    case Unary::mish:
      // d/dx x·tanh(sp(x)) = tanh(sp) + x·sech²(sp)·σ(x), since sp'(x) = σ(x).
      return apply_unary_backward(dx, x, y, dy, [](T u, T, T g) {
        const T t = std::tanh(softplus_of(u));
        return g * (t + u * (T(1) - t * t) * sigmoid_of(u));
      });
    case Unary::square:
      return apply_unary_backward(dx, x, y, dy, [](T u, T, T g) { return g * T(2) * u; });
    case Unary::sqrt:
      return apply_unary_backward(dx, x, y, dy, [](T, T v, T g) { return g / (T(2) * v); });
    case Unary::abs:
      return apply_unary_backward(dx, x, y, dy, [](T u, T, T g) { return u > T(0) ? g : (u < T(0) ? -g : T(0)); });
  }
}

template <class T>
void clamp(View<T> out, In<T> x, T lo, T hi) {
  check_shapes(out.shape == x.shape, "clamp", "out and x differ", out.shape, x.shape);
  apply_unary(out, x, [lo, hi](T v) { return std::min(std::max(v, lo), hi); });
}

template <class T>
void clamp_backward(View<T> dx, In<T> x, In<T> dy, T lo, T hi) {
  check_shapes(dx.shape == x.shape && dy.shape == x.shape, "clamp_backward", "dx/dy and x differ", dx.shape, x.shape);
  apply_unary_backward(dx, x, x, dy, [lo, hi](T u, T, T g) { return u >= lo && u <= hi ? g : T(0); });
}

template <class T>
void axpby(View<T> out, T alpha, In<T> x, T beta) {
  check_shapes(out.numel() == x.numel(), "axpby", "element counts differ", out.shape, x.shape);
  const I64 n = out.numel();
  if (beta == T(0)) {
    for (I64 i = 0; i < n; ++i) out.data[i] = alpha * x.data[i];
  } else {
    for (I64 i = 0; i < n; ++i) out.data[i] = alpha * x.data[i] + beta * out.data[i];
  }
}

template <class T>
void add_scalar(View<T> out, In<T> x, T c) {
  check_shapes(out.shape == x.shape, "add_scalar", "out and x differ", out.shape, x.shape);
  apply_unary(out, x, [c](T v) { return v + c; });
}

template <class T>
void fill(View<T> out, T value) {
  std::fill(out.data, out.data + out.numel(), value);
}

template <class T>
void copy(View<T> out, In<T> x) {
  check_shapes(out.numel() == x.numel(), "copy", "element counts differ", out.shape, x.shape);
  if (out.numel() > 0 && out.data != x.data) std::memmove(out.data, x.data, sizeof(T) * std::size_t(out.numel()));
}

template <class T>
bool all_finite(View<const T> x) {
  bool ok = true;
  for (I64 i = 0; i < x.numel(); ++i) ok &= std::isfinite(x.data[i]);
  return ok;
}

template <class T>
T sum_all(View<const T> x) {
  T s = 0;
  for (I64 i = 0; i < x.numel(); ++i) s += x.data[i];
  return s;
}

template <class T>
void sum_axis(View<T> out, In<T> x, int axis, bool accumulate) {
  reduce_axis<T>(out, x, axis, T(1), accumulate, "sum_axis");
}

template <class T>
void mean_axis(View<T> out, In<T> x, int axis, bool accumulate) {
  const I64 n = x.shape[axis];
  core::check(n > 0, "mean_axis: empty axis");
  reduce_axis<T>(out, x, axis, T(1) / T(n), accumulate, "mean_axis");
}

template <class T>
void max_axis(View<T> out, In<T> x, int axis) {
  const int ax = x.shape.axis_index(axis);
  check_shapes(out.shape == x.shape.without(ax) || out.shape == x.shape.with(ax, 1), "max_axis",
               "out must be x without the axis (or with it set to 1)", out.shape, x.shape);
  const I64 outer = x.shape.outer(ax), n = x.shape[ax], inner = x.shape.inner(ax);
  core::check(n > 0, "max_axis: empty axis");
  for (I64 o = 0; o < outer; ++o) {
    T* op = out.data + o * inner;
    std::memcpy(op, x.data + o * n * inner, sizeof(T) * std::size_t(inner));
    for (I64 a = 1; a < n; ++a) {
      const T* xp = x.data + (o * n + a) * inner;
      for (I64 i = 0; i < inner; ++i) op[i] = xp[i] > op[i] ? xp[i] : op[i];
    }
  }
}

template <class T>
void broadcast_axis(View<T> out, In<T> x, int axis, T scale, bool accumulate) {
  const int ax = out.shape.axis_index(axis);
  check_shapes(x.shape == out.shape.without(ax) || x.shape == out.shape.with(ax, 1), "broadcast_axis",
               "x must be out without the axis (or with it set to 1)", x.shape, out.shape);
  const I64 outer = out.shape.outer(ax), n = out.shape[ax], inner = out.shape.inner(ax);
  for (I64 o = 0; o < outer; ++o) {
    const T* xp = x.data + o * inner;
    for (I64 a = 0; a < n; ++a) {
      T* op = out.data + (o * n + a) * inner;
      if (accumulate) {
        for (I64 i = 0; i < inner; ++i) op[i] += scale * xp[i];
      } else {
        for (I64 i = 0; i < inner; ++i) op[i] = scale * xp[i];
      }
    }
  }
}

template <class T>
void reduce_leading(View<T> out, In<T> x, bool accumulate) {
  check_shapes(broadcasts_to<T>(out.shape, x.shape), "reduce_leading", "out is not a suffix of x", out.shape, x.shape);
  const I64 n = out.numel(), rows = n == 0 ? 0 : x.numel() / n;
  if (!accumulate) fill<T>(out, T(0));
  for (I64 r = 0; r < rows; ++r) {
    const T* xp = x.data + r * n;
    for (I64 i = 0; i < n; ++i) out.data[i] += xp[i];
  }
}

template <class T>
void broadcast_leading(View<T> out, In<T> x, bool accumulate) {
  check_shapes(broadcasts_to<T>(x.shape, out.shape), "broadcast_leading", "x is not a suffix of out", x.shape,
               out.shape);
  const I64 n = x.numel(), rows = n == 0 ? 0 : out.numel() / n;
  for (I64 r = 0; r < rows; ++r) {
    T* op = out.data + r * n;
    if (accumulate) {
      for (I64 i = 0; i < n; ++i) op[i] += x.data[i];
    } else {
      std::memcpy(op, x.data, sizeof(T) * std::size_t(n));
    }
  }
}

#define MIMIC_TENSOR_OPS(T)                                             \
  template void binary<T>(Binary, View<T>, In<T>, In<T>);               \
  template void add<T>(View<T>, In<T>, In<T>);                          \
  template void sub<T>(View<T>, In<T>, In<T>);                          \
  template void mul<T>(View<T>, In<T>, In<T>);                          \
  template void div<T>(View<T>, In<T>, In<T>);                          \
  template void unary<T>(Unary, View<T>, In<T>);                        \
  template void unary_backward<T>(Unary, View<T>, In<T>, In<T>, In<T>); \
  template void clamp<T>(View<T>, In<T>, T, T);                         \
  template void clamp_backward<T>(View<T>, In<T>, In<T>, T, T);         \
  template void axpby<T>(View<T>, T, In<T>, T);                         \
  template void add_scalar<T>(View<T>, In<T>, T);                       \
  template void fill<T>(View<T>, T);                                    \
  template void copy<T>(View<T>, In<T>);                                \
  template bool all_finite<T>(View<const T>);                           \
  template T sum_all<T>(View<const T>);                                 \
  template void sum_axis<T>(View<T>, In<T>, int, bool);                 \
  template void mean_axis<T>(View<T>, In<T>, int, bool);                \
  template void max_axis<T>(View<T>, In<T>, int);                       \
  template void broadcast_axis<T>(View<T>, In<T>, int, T, bool);        \
  template void reduce_leading<T>(View<T>, In<T>, bool);                \
  template void broadcast_leading<T>(View<T>, In<T>, bool);

MIMIC_TENSOR_OPS(float)
MIMIC_TENSOR_OPS(double)

}  // namespace mimic::tensor
