module;
#include <algorithm>
#include <cstdint>
#include <span>
module mimic.autodiff;

import mimic.core;
import mimic.tensor;

// One backward rule per primitive, each a call to a tensor kernel that ADDS into the input
// gradients. The switch runs once per node, never per element.

namespace mimic::autodiff {

namespace tn = mimic::tensor;
using I64 = std::int64_t;

namespace {

Trans flip(Trans t) { return t == Trans::no ? Trans::yes : Trans::no; }

// Visits [0, n) in blocks of the smaller operand's period; a, b and either gradient are indexed
// by the block's offset modulo their own size (they are trailing suffixes of the result shape).
template <class F>
void for_blocks(I64 n, I64 na, I64 nb, F&& body) {
  const I64 inner = std::min(na, nb);
  if (inner == 0) return;
  for (I64 o = 0; o < n; o += inner) body(o, o % na, o % nb, inner);
}

}  // namespace

template <class T>
void TapeOf<T>::backward_binary(const Node& n) {
  const View<const T> a = val(n.in[0]), b = val(n.in[1]);
  const View<T> da = grad_of(n.in[0]), db = grad_of(n.in[1]);
  const T* g = n.grad;
  const T* y = n.value;
  const I64 size = n.shape.numel(), na = a.numel(), nb = b.numel();
  switch (tn::Binary(n.p0)) {
    case tn::Binary::add:
    case tn::Binary::sub: {
      const T sign_b = tn::Binary(n.p0) == tn::Binary::add ? T(1) : T(-1);
      for_blocks(size, na, nb, [&](I64 o, I64 ao, I64 bo, I64 len) {
        if (da.data)
          for (I64 i = 0; i < len; ++i) da.data[ao + i] += g[o + i];
        if (db.data)
          for (I64 i = 0; i < len; ++i) db.data[bo + i] += sign_b * g[o + i];
      });
      break;
    }
    case tn::Binary::mul:
      for_blocks(size, na, nb, [&](I64 o, I64 ao, I64 bo, I64 len) {
        if (da.data)
          for (I64 i = 0; i < len; ++i) da.data[ao + i] += g[o + i] * b.data[bo + i];
        if (db.data)
          for (I64 i = 0; i < len; ++i) db.data[bo + i] += g[o + i] * a.data[ao + i];
      });
      break;
    case tn::Binary::div:
      // y = a / b: da = g / b, db = −g·a/b² = −g·y/b.
      for_blocks(size, na, nb, [&](I64 o, I64 ao, I64 bo, I64 len) {
        if (da.data)
          for (I64 i = 0; i < len; ++i) da.data[ao + i] += g[o + i] / b.data[bo + i];
        if (db.data)
          for (I64 i = 0; i < len; ++i) db.data[bo + i] -= g[o + i] * y[o + i] / b.data[bo + i];
      });
      break;
    default:
      core::fail("Tape::backward: binary op without a rule");
  }
}

template <class T>
void TapeOf<T>::backward_matmul(const Node& n) {
  const View<const T> a = val(n.in[0]), b = val(n.in[1]);
  const View<T> da = grad_of(n.in[0]), db = grad_of(n.in[1]);
  const View<const T> dc{n.grad, n.shape};
  const Trans ta = Trans(n.p0), tb = Trans(n.p1);
  // C = op(A)·op(B): d op(A) = dC·op(B)ᵀ and d op(B) = op(A)ᵀ·dC, written back in each operand's
  // stored orientation.
  auto one = [&](View<T> dA, View<T> dB, View<const T> A, View<const T> B, View<const T> dC) {
    if (dA.data) {
      if (ta == Trans::no) {
        tn::matmul<T>(dA, dC, B, Trans::no, flip(tb), true);
      } else {
        tn::matmul<T>(dA, B, dC, tb, Trans::yes, true);
      }
    }
    if (dB.data) {
      if (tb == Trans::no) {
        tn::matmul<T>(dB, A, dC, flip(ta), Trans::no, true);
      } else {
        tn::matmul<T>(dB, dC, A, Trans::yes, ta, true);
      }
    }
  };
  if (a.rank() == 2) {
    one(da, db, a, b, dc);
    return;
  }
  const bool shared_b = b.rank() == 2;  // dB accumulates over the batch
  for (I64 i = 0; i < a.shape[0]; ++i) {
    one(da.data ? da.row(i) : View<T>{}, db.data ? (shared_b ? db : db.row(i)) : View<T>{}, a.row(i),
        shared_b ? b : b.row(i), dc.row(i));
  }
}

template <class T>
void TapeOf<T>::backward_node(const Node& n) {
  const View<const T> dy{n.grad, n.shape};
  const View<T> dx = grad_of(n.in[0]);
  switch (n.op) {
    case Op::input:
    case Op::param:
    case Op::leaf:
    case Op::reshape:  // its gradient buffer is its input's
      return;
    case Op::binary:
      return backward_binary(n);
    case Op::unary:
      if (dx.data) tn::unary_backward<T>(tn::Unary(n.p0), dx, val(n.in[0]), {n.value, n.shape}, dy);
      return;
    case Op::clamp:
      if (dx.data) tn::clamp_backward<T>(dx, val(n.in[0]), dy, n.s0, n.s1);
      return;
    case Op::add_scalar:
      if (dx.data) tn::axpby<T>(dx, T(1), dy, T(1));
      return;
    case Op::mul_scalar:
      if (dx.data) tn::axpby<T>(dx, n.s0, dy, T(1));
      return;
    case Op::matmul:
      return backward_matmul(n);
    case Op::linear: {
      const View<const T> x = val(n.in[0]), w = val(n.in[1]);
      const I64 rows = x.numel() / std::max<I64>(1, x.shape[-1]);
      const View<const T> dy2 = dy.reshape(Shape{rows, w.shape[0]});
      const View<const T> x2 = x.reshape(Shape{rows, w.shape[1]});
      if (dx.data) tn::matmul<T>(dx.reshape(x2.shape), dy2, w, Trans::no, Trans::no, true);
      const View<T> dw = grad_of(n.in[1]);
      if (dw.data) tn::matmul<T>(dw, dy2, x2, Trans::yes, Trans::no, true);
      const View<T> db = grad_of(n.in[2]);
      if (db.data) tn::reduce_leading<T>(db, dy2, true);
      return;
    }
    case Op::transpose:
      if (dx.data) tn::transpose<T>(dx, dy, true);
      return;
    case Op::broadcast_leading:
      if (dx.data) tn::reduce_leading<T>(dx, dy, true);
      return;
    case Op::broadcast_axis:
      if (dx.data) tn::sum_axis<T>(dx, dy, int(n.p0), true);
      return;
    case Op::sum:
      if (dx.data) tn::broadcast_axis<T>(dx, dy, int(n.p0), T(1), true);
      return;
    case Op::mean:
      if (dx.data) tn::broadcast_axis<T>(dx, dy, int(n.p0), T(1) / T(dx.shape[int(n.p0)]), true);
      return;
    case Op::concat: {
      I64 offset = 0;
      for (I64 i = 0; i < n.p2; ++i) {
        const std::int32_t part = extra_inputs_[std::size_t(n.p1 + i)];
        const View<T> dp = grad_of(part);
        if (dp.data) tn::slice<T>(dp, dy, int(n.p0), offset, true);
        offset += nodes_[std::size_t(part)].shape[int(n.p0)];
      }
      return;
    }
    case Op::slice:
      if (dx.data) tn::slice_backward<T>(dx, dy, int(n.p0), n.p1);
      return;
    case Op::gather_rows:
      if (dx.data) tn::gather_rows_backward<T>(dx, dy, std::span<const I64>(indices_.data() + n.p1, std::size_t(n.p2)));
      return;
    case Op::gather_last:
      if (dx.data) tn::gather_last_backward<T>(dx, dy, std::span<const I64>(indices_.data() + n.p1, std::size_t(n.p2)));
      return;
    case Op::log_softmax:
      if (dx.data) tn::log_softmax_backward<T>(dx, {n.value, n.shape}, dy);
      return;
    case Op::conv1d:
      tn::conv1d_backward<T>(dx, grad_of(n.in[1]), grad_of(n.in[2]), dy, val(n.in[0]), val(n.in[1]), int(n.p0),
                             int(n.p1));
      return;
    case Op::conv_transpose1d:
      tn::conv_transpose1d_backward<T>(dx, grad_of(n.in[1]), grad_of(n.in[2]), dy, val(n.in[0]), val(n.in[1]),
                                       int(n.p0), int(n.p1));
      return;
    case Op::group_norm: {
      const Shape stats{n.shape[0], n.p0};
      tn::group_norm_backward<T>(dx, grad_of(n.in[1]), grad_of(n.in[2]), dy, val(n.in[0]), {n.aux, stats},
                                 {n.aux + stats.numel(), stats}, n.in[1] >= 0 ? val(n.in[1]) : View<const T>{},
                                 int(n.p0));
      return;
    }
  }
}

#define MIMIC_AUTODIFF_BACKWARD(T)                       \
  template void TapeOf<T>::backward_binary(const Node&); \
  template void TapeOf<T>::backward_matmul(const Node&); \
  template void TapeOf<T>::backward_node(const Node&);

MIMIC_AUTODIFF_BACKWARD(float)
MIMIC_AUTODIFF_BACKWARD(double)

}  // namespace mimic::autodiff
