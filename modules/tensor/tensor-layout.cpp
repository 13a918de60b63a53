module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
module mimic.tensor;

import mimic.core;

// Matrix products on views, layout ops (transpose, concat, slice, gather) and log_softmax.

namespace mimic::tensor {
namespace {

using I64 = std::int64_t;

int as_int(I64 v, const char* what) {
  core::check(v >= 0 && v <= std::numeric_limits<int>::max(), what);
  return static_cast<int>(v);
}

struct MatDims {
  I64 rows, cols;
};

MatDims op_dims(const Shape& s, Trans t) {  // sizes of op(X) for the last two axes of s
  const I64 r = s[-2], c = s[-1];
  return t == Trans::no ? MatDims{r, c} : MatDims{c, r};
}

}  // namespace

template <class T>
void matmul(View<T> out, In<T> a, In<T> b, Trans ta, Trans tb, bool accumulate) {
  check_shapes(a.rank() == 2 && b.rank() == 2 && out.rank() == 2, "matmul", "operands must be rank 2 (a, b)", a.shape,
               b.shape);
  const MatDims da = op_dims(a.shape, ta), db = op_dims(b.shape, tb);
  check_shapes(da.cols == db.rows, "matmul", "inner sizes differ (a, b)", a.shape, b.shape);
  check_shapes(out.shape == Shape{da.rows, db.cols}, "matmul", "out does not match op(a)·op(b) (out, a)", out.shape,
               a.shape);
  gemm(ta, tb, as_int(da.rows, "matmul: m"), as_int(db.cols, "matmul: n"), as_int(da.cols, "matmul: k"), T(1), a.data,
       std::max(1, int(a.shape[1])), b.data, std::max(1, int(b.shape[1])), accumulate ? T(1) : T(0), out.data,
       std::max(1, int(db.cols)));
}

template <class T>
void bmm(View<T> out, In<T> a, In<T> b, Trans ta, Trans tb, bool accumulate) {
  check_shapes(a.rank() == 3 && (b.rank() == 3 || b.rank() == 2) && out.rank() == 3, "bmm",
               "a must be rank 3 and b rank 3 or 2 (a, b)", a.shape, b.shape);
  const I64 batch = a.shape[0];
  check_shapes(b.rank() == 2 || b.shape[0] == batch, "bmm", "batch sizes differ (a, b)", a.shape, b.shape);
  const MatDims da = op_dims(a.shape, ta), db = op_dims(b.shape, tb);
  check_shapes(da.cols == db.rows, "bmm", "inner sizes differ (a, b)", a.shape, b.shape);
  check_shapes(out.shape == Shape{batch, da.rows, db.cols}, "bmm", "out does not match op(a)·op(b) (out, a)", out.shape,
               a.shape);
  const I64 sa = a.shape[1] * a.shape[2], sb = b.rank() == 3 ? b.shape[1] * b.shape[2] : 0;
  const I64 so = da.rows * db.cols;
  for (I64 i = 0; i < batch; ++i) {
    gemm(ta, tb, int(da.rows), int(db.cols), int(da.cols), T(1), a.data + i * sa, std::max(1, int(a.shape[2])),
         b.data + i * sb, std::max(1, int(b.shape[-1])), accumulate ? T(1) : T(0), out.data + i * so,
         std::max(1, int(db.cols)));
  }
}

template <class T>
void linear(View<T> out, In<T> x, In<T> w, In<T> bias) {
  check_shapes(w.rank() == 2 && x.rank() >= 1 && x.shape[-1] == w.shape[1], "linear",
               "x's last size must equal w's in-features (x, w)", x.shape, w.shape);
  check_shapes(out.shape == x.shape.with(-1, w.shape[0]), "linear", "out must be x with out-features (out, x)",
               out.shape, x.shape);
  const bool has_bias = bias.data != nullptr;
  if (has_bias)
    check_shapes(bias.shape == Shape{w.shape[0]}, "linear", "bias must be (out-features) (bias, w)", bias.shape,
                 w.shape);
  const I64 rows = x.numel() / std::max<I64>(1, x.shape[-1]), n = w.shape[0], k = w.shape[1];
  if (has_bias) {
    // Start from the bias and let gemm accumulate onto it: one pass over out instead of two.
    for (I64 r = 0; r < rows; ++r) std::memcpy(out.data + r * n, bias.data, sizeof(T) * std::size_t(n));
  }
  gemm(Trans::no, Trans::yes, as_int(rows, "linear: rows"), as_int(n, "linear: n"), as_int(k, "linear: k"), T(1),
       x.data, std::max<int>(1, int(k)), w.data, std::max<int>(1, int(k)), has_bias ? T(1) : T(0), out.data,
       std::max<int>(1, int(n)));
}

template <class T>
void transpose(View<T> out, In<T> x, bool accumulate) {
  check_shapes(x.rank() >= 2, "transpose", "x must have rank ≥ 2 (x, out)", x.shape, out.shape);
  Shape want = x.shape;
  std::swap(want.dims[want.rank - 2], want.dims[want.rank - 1]);
  check_shapes(out.shape == want, "transpose", "out must be x with the last two axes swapped (out, x)", out.shape,
               x.shape);
  const I64 r = x.shape[-2], c = x.shape[-1], batch = x.shape.outer(-2);
  constexpr I64 kB = 16;  // block so both the reads and the strided writes stay in a few lines
  for (I64 bi = 0; bi < batch; ++bi) {
    const T* xp = x.data + bi * r * c;
    T* op = out.data + bi * r * c;
    for (I64 i0 = 0; i0 < r; i0 += kB)
      for (I64 j0 = 0; j0 < c; j0 += kB)
        for (I64 i = i0; i < std::min(r, i0 + kB); ++i)
          for (I64 j = j0; j < std::min(c, j0 + kB); ++j) {
            if (accumulate) {
              op[j * r + i] += xp[i * c + j];
            } else {
              op[j * r + i] = xp[i * c + j];
            }
          }
  }
}

template <class T>
void concat(View<T> out, std::span<const In<T>> parts, int axis) {
  core::check(!parts.empty(), "concat: no parts");
  const int ax = out.shape.axis_index(axis);
  I64 total = 0;
  for (const auto& p : parts) {
    check_shapes(p.shape == out.shape.with(ax, p.shape.rank == out.shape.rank ? p.shape[ax] : -1), "concat",
                 "a part differs from out off the concat axis (part, out)", p.shape, out.shape);
    total += p.shape[ax];
  }
  check_shapes(total == out.shape[ax], "concat", "parts' sizes along the axis do not add up (first part, out)",
               parts[0].shape, out.shape);
  const I64 outer = out.shape.outer(ax), inner = out.shape.inner(ax), row = out.shape[ax] * inner;
  for (I64 o = 0; o < outer; ++o) {
    I64 offset = 0;
    for (const auto& p : parts) {
      const I64 len = p.shape[ax] * inner;
      if (len > 0) std::memcpy(out.data + o * row + offset, p.data + o * len, sizeof(T) * std::size_t(len));
      offset += len;
    }
  }
}

template <class T>
void slice(View<T> out, In<T> x, int axis, I64 start, bool accumulate) {
  const int ax = x.shape.axis_index(axis);
  const I64 len = out.shape.rank == x.shape.rank ? out.shape[ax] : -1;
  check_shapes(len >= 0 && out.shape == x.shape.with(ax, len) && start >= 0 && start + len <= x.shape[ax], "slice",
               "out must be x with a smaller in-range axis (out, x)", out.shape, x.shape);
  const I64 outer = x.shape.outer(ax), inner = x.shape.inner(ax), n = x.shape[ax];
  for (I64 o = 0; o < outer; ++o) {
    const T* xp = x.data + (o * n + start) * inner;
    T* op = out.data + o * len * inner;
    if (accumulate) {
      for (I64 i = 0; i < len * inner; ++i) op[i] += xp[i];
    } else if (len * inner > 0) {
      std::memcpy(op, xp, sizeof(T) * std::size_t(len * inner));
    }
  }
}

template <class T>
void slice_backward(View<T> dx, In<T> dy, int axis, I64 start) {
  const int ax = dx.shape.axis_index(axis);
  const I64 len = dy.shape.rank == dx.shape.rank ? dy.shape[ax] : -1;
  check_shapes(len >= 0 && dy.shape == dx.shape.with(ax, len) && start >= 0 && start + len <= dx.shape[ax],
               "slice_backward", "dy must be dx with a smaller in-range axis (dy, dx)", dy.shape, dx.shape);
  const I64 outer = dx.shape.outer(ax), inner = dx.shape.inner(ax), n = dx.shape[ax];
  for (I64 o = 0; o < outer; ++o) {
    T* xp = dx.data + (o * n + start) * inner;
    const T* yp = dy.data + o * len * inner;
    for (I64 i = 0; i < len * inner; ++i) xp[i] += yp[i];
  }
}

template <class T>
void gather_rows(View<T> out, In<T> x, std::span<const I64> index) {
  check_shapes(x.rank() >= 1 && out.shape == x.shape.with(0, I64(index.size())), "gather_rows",
               "out must be x with index.size() rows (out, x)", out.shape, x.shape);
  const I64 row = x.shape.inner(0), n = x.shape[0];
  for (std::size_t i = 0; i < index.size(); ++i) {
    core::check(index[i] >= 0 && index[i] < n, "gather_rows: index out of range");
    std::memcpy(out.data + I64(i) * row, x.data + index[i] * row, sizeof(T) * std::size_t(row));
  }
}

template <class T>
void gather_rows_backward(View<T> dx, In<T> dy, std::span<const I64> index) {
  check_shapes(dx.rank() >= 1 && dy.shape == dx.shape.with(0, I64(index.size())), "gather_rows_backward",
               "dy must be dx with index.size() rows (dy, dx)", dy.shape, dx.shape);
  const I64 row = dx.shape.inner(0), n = dx.shape[0];
  for (std::size_t i = 0; i < index.size(); ++i) {
    core::check(index[i] >= 0 && index[i] < n, "gather_rows_backward: index out of range");
    T* xp = dx.data + index[i] * row;
    const T* yp = dy.data + I64(i) * row;
    for (I64 j = 0; j < row; ++j) xp[j] += yp[j];
  }
}

template <class T>
void gather_last(View<T> out, In<T> x, std::span<const I64> index) {
  check_shapes(x.rank() >= 1 && out.numel() == x.shape.outer(-1) && I64(index.size()) == out.numel(), "gather_last",
               "out and index need one entry per row of x (out, x)", out.shape, x.shape);
  const I64 n = x.shape[-1];
  for (std::size_t r = 0; r < index.size(); ++r) {
    core::check(index[r] >= 0 && index[r] < n, "gather_last: index out of range");
    out.data[r] = x.data[I64(r) * n + index[r]];
  }
}

template <class T>
void gather_last_backward(View<T> dx, In<T> dy, std::span<const I64> index) {
  check_shapes(dx.rank() >= 1 && dy.numel() == dx.shape.outer(-1) && I64(index.size()) == dy.numel(),
               "gather_last_backward", "dy and index need one entry per row of dx (dy, dx)", dy.shape, dx.shape);
  const I64 n = dx.shape[-1];
  for (std::size_t r = 0; r < index.size(); ++r) {
    core::check(index[r] >= 0 && index[r] < n, "gather_last_backward: index out of range");
    dx.data[I64(r) * n + index[r]] += dy.data[r];
  }
}

template <class T>
void log_softmax(View<T> out, In<T> x) {
  check_shapes(out.shape == x.shape && x.rank() >= 1, "log_softmax", "out and x differ", out.shape, x.shape);
  const I64 n = x.shape[-1], rows = x.shape.outer(-1);
  for (I64 r = 0; r < rows; ++r) {
    const T* xp = x.data + r * n;
    T* op = out.data + r * n;
    T mx = -std::numeric_limits<T>::infinity();
    for (I64 j = 0; j < n; ++j) mx = std::max(mx, xp[j]);
    T s = 0;
    for (I64 j = 0; j < n; ++j) s += std::exp(xp[j] - mx);
    const T lse = mx + std::log(s);
    for (I64 j = 0; j < n; ++j) op[j] = xp[j] - lse;
  }
}

template <class T>
void log_softmax_backward(View<T> dx, In<T> y, In<T> dy) {
  check_shapes(dx.shape == y.shape && dy.shape == y.shape && y.rank() >= 1, "log_softmax_backward",
               "dx/dy and y differ", dx.shape, y.shape);
  const I64 n = y.shape[-1], rows = y.shape.outer(-1);
  for (I64 r = 0; r < rows; ++r) {
    const T* yp = y.data + r * n;
    const T* gp = dy.data + r * n;
    T* xp = dx.data + r * n;
    T s = 0;
    for (I64 j = 0; j < n; ++j) s += gp[j];
    for (I64 j = 0; j < n; ++j) xp[j] += gp[j] - std::exp(yp[j]) * s;
  }
}

#define MIMIC_TENSOR_LAYOUT(T)                                                 \
  template void matmul<T>(View<T>, In<T>, In<T>, Trans, Trans, bool);          \
  template void bmm<T>(View<T>, In<T>, In<T>, Trans, Trans, bool);             \
  template void linear<T>(View<T>, In<T>, In<T>, In<T>);                       \
  template void transpose<T>(View<T>, In<T>, bool);                            \
  template void concat<T>(View<T>, std::span<const In<T>>, int);               \
  template void slice<T>(View<T>, In<T>, int, I64, bool);                      \
  template void slice_backward<T>(View<T>, In<T>, int, I64);                   \
  template void gather_rows<T>(View<T>, In<T>, std::span<const I64>);          \
  template void gather_rows_backward<T>(View<T>, In<T>, std::span<const I64>); \
  template void gather_last<T>(View<T>, In<T>, std::span<const I64>);          \
  template void gather_last_backward<T>(View<T>, In<T>, std::span<const I64>); \
  template void log_softmax<T>(View<T>, In<T>);                                \
  template void log_softmax_backward<T>(View<T>, In<T>, In<T>);

MIMIC_TENSOR_LAYOUT(float)
MIMIC_TENSOR_LAYOUT(double)

}  // namespace mimic::tensor
