module;
#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <span>
module mimic.autodiff;

import mimic.core;
import mimic.tensor;

// Forward construction of every primitive: validate, allocate the output in the arena, run the
// tensor kernel once, record the node. The backward rules are in autodiff-backward.cpp.

namespace mimic::autodiff {

namespace tn = mimic::tensor;

template <class T>
Var TapeOf<T>::binary_op(std::int64_t kind, Var a, Var b) {
  const Node& na = node(a);
  const Node& nb = node(b);
  // The result has the larger shape; the other operand must be a trailing suffix of it.
  const Shape out = na.shape.rank >= nb.shape.rank ? na.shape : nb.shape;
  tn::check_shapes(out.ends_with(na.shape) && out.ends_with(nb.shape), "Tape::binary",
                   "operands do not broadcast over leading dims (a, b)", na.shape, nb.shape);
  Node n;
  n.op = Op::binary;
  n.p0 = kind;
  n.in[0] = a.index;
  n.in[1] = b.index;
  n.shape = out;
  n.needs_grad = na.needs_grad || nb.needs_grad;
  n.value = alloc(out.numel());
  tn::binary<T>(tn::Binary(kind), {n.value, out}, val(a.index), val(b.index));
  return push(n);
}

template <class T>
Var TapeOf<T>::add(Var a, Var b) {
  return binary_op(std::int64_t(tn::Binary::add), a, b);
}
template <class T>
Var TapeOf<T>::sub(Var a, Var b) {
  return binary_op(std::int64_t(tn::Binary::sub), a, b);
}
template <class T>
Var TapeOf<T>::mul(Var a, Var b) {
  return binary_op(std::int64_t(tn::Binary::mul), a, b);
}
template <class T>
Var TapeOf<T>::div(Var a, Var b) {
  return binary_op(std::int64_t(tn::Binary::div), a, b);
}

template <class T>
Var TapeOf<T>::elementwise(Op op, std::int64_t kind, Var x, T s0, T s1) {
  const Node& nx = node(x);
  Node n;
  n.op = op;
  n.p0 = kind;
  n.s0 = s0;
  n.s1 = s1;
  n.in[0] = x.index;
  n.shape = nx.shape;
  n.needs_grad = nx.needs_grad;
  n.value = alloc(nx.shape.numel());
  const View<T> out{n.value, n.shape};
  const View<const T> in = val(x.index);
  switch (op) {
    case Op::unary:
      tn::unary<T>(tn::Unary(kind), out, in);
      break;
    case Op::clamp:
      tn::clamp<T>(out, in, s0, s1);
      break;
    case Op::add_scalar:
      tn::add_scalar<T>(out, in, s0);
      break;
    case Op::mul_scalar:
      tn::axpby<T>(out, s0, in, T(0));
      break;
    default:
      core::fail("Tape::elementwise: not an elementwise op");
  }
  return push(n);
}

template <class T>
Var TapeOf<T>::neg(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::neg), x);
}
template <class T>
Var TapeOf<T>::exp(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::exp), x);
}
template <class T>
Var TapeOf<T>::log(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::log), x);
}
template <class T>
Var TapeOf<T>::tanh(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::tanh), x);
}
template <class T>
Var TapeOf<T>::relu(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::relu), x);
}
template <class T>
Var TapeOf<T>::sigmoid(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::sigmoid), x);
}
template <class T>
Var TapeOf<T>::softplus(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::softplus), x);
}
template <class T>
Var TapeOf<T>::mish(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::mish), x);
}
template <class T>
Var TapeOf<T>::square(Var x) {
  return elementwise(Op::unary, std::int64_t(tn::Unary::square), x);
}
template <class T>
Var TapeOf<T>::clamp(Var x, T lo, T hi) {
  core::check(lo <= hi, "Tape::clamp: lo > hi");
  return elementwise(Op::clamp, 0, x, lo, hi);
}
template <class T>
Var TapeOf<T>::add_scalar(Var x, T c) {
  return elementwise(Op::add_scalar, 0, x, c);
}
template <class T>
Var TapeOf<T>::mul_scalar(Var x, T c) {
  return elementwise(Op::mul_scalar, 0, x, c);
}

template <class T>
Var TapeOf<T>::matmul(Var a, Var b, Trans ta, Trans tb) {
  const Node& na = node(a);
  const Node& nb = node(b);
  tn::check_shapes(
      (na.shape.rank == 2 && nb.shape.rank == 2) || (na.shape.rank == 3 && nb.shape.rank >= 2 && nb.shape.rank <= 3),
      "Tape::matmul", "needs rank 2 x 2 or 3 x (3 or 2) (a, b)", na.shape, nb.shape);
  const std::int64_t m = ta == Trans::no ? na.shape[-2] : na.shape[-1];
  const std::int64_t ka = ta == Trans::no ? na.shape[-1] : na.shape[-2];
  const std::int64_t kb = tb == Trans::no ? nb.shape[-2] : nb.shape[-1];
  const std::int64_t nn = tb == Trans::no ? nb.shape[-1] : nb.shape[-2];
  tn::check_shapes(ka == kb, "Tape::matmul", "inner sizes differ (a, b)", na.shape, nb.shape);
  Node n;
  n.op = Op::matmul;
  n.p0 = std::int64_t(ta);
  n.p1 = std::int64_t(tb);
  n.in[0] = a.index;
  n.in[1] = b.index;
  n.shape = na.shape.rank == 2 ? Shape{m, nn} : Shape{na.shape[0], m, nn};
  n.needs_grad = na.needs_grad || nb.needs_grad;
  n.value = alloc(n.shape.numel());
  if (na.shape.rank == 2) {
    tn::matmul<T>({n.value, n.shape}, val(a.index), val(b.index), ta, tb);
  } else {
    tn::bmm<T>({n.value, n.shape}, val(a.index), val(b.index), ta, tb);
  }
  return push(n);
}

template <class T>
Var TapeOf<T>::linear(Var x, Var w, Var b) {
  const Node& nx = node(x);
  const Node& nw = node(w);
  tn::check_shapes(nw.shape.rank == 2 && nx.shape.rank >= 1, "Tape::linear", "needs x (..., in) and w (out, in) (x, w)",
                   nx.shape, nw.shape);
  Node n;
  n.op = Op::linear;
  n.in[0] = x.index;
  n.in[1] = w.index;
  n.in[2] = b.valid() ? b.index : -1;
  n.shape = nx.shape.with(-1, nw.shape[0]);
  n.needs_grad = nx.needs_grad || nw.needs_grad || (b.valid() && node(b).needs_grad);
  n.value = alloc(n.shape.numel());
  tn::linear<T>({n.value, n.shape}, val(x.index), val(w.index), b.valid() ? val(b.index) : View<const T>{});
  return push(n);
}

template <class T>
Var TapeOf<T>::transpose(Var x) {
  const Node& nx = node(x);
  tn::check_shapes(nx.shape.rank >= 2, "Tape::transpose", "needs rank ≥ 2 (x, x)", nx.shape, nx.shape);
  Node n;
  n.op = Op::transpose;
  n.in[0] = x.index;
  n.shape = nx.shape;
  std::swap(n.shape.dims[n.shape.rank - 2], n.shape.dims[n.shape.rank - 1]);
  n.needs_grad = nx.needs_grad;
  n.value = alloc(n.shape.numel());
  tn::transpose<T>({n.value, n.shape}, val(x.index));
  return push(n);
}

template <class T>
Var TapeOf<T>::reshape(Var x, Shape shape) {
  const Node& nx = node(x);
  tn::check_shapes(shape.numel() == nx.shape.numel(), "Tape::reshape", "element counts differ (new, old)", shape,
                   nx.shape);
  Node n;
  n.op = Op::reshape;
  n.in[0] = x.index;
  n.shape = shape;
  n.needs_grad = nx.needs_grad;
  n.value = nx.value;  // an alias: reshape is free, and so is its backward (the gradient aliases too)
  return push(n);
}

template <class T>
Var TapeOf<T>::broadcast(Var x, Shape shape) {
  const Node& nx = node(x);
  Node n;
  n.in[0] = x.index;
  n.shape = shape;
  n.needs_grad = nx.needs_grad;
  if (shape.ends_with(nx.shape)) {
    n.op = Op::broadcast_leading;
  } else {
    int axis = -1, differing = 0;
    if (nx.shape.rank == shape.rank) {
      for (int i = 0; i < shape.rank; ++i)
        if (nx.shape.dims[i] != shape.dims[i]) {
          axis = i;
          ++differing;
        }
    }
    tn::check_shapes(differing == 1 && nx.shape.dims[axis] == 1, "Tape::broadcast",
                     "x must be a suffix of the target or differ in one size-1 axis (x, target)", nx.shape, shape);
    n.op = Op::broadcast_axis;
    n.p0 = axis;
  }
  n.value = alloc(shape.numel());
  if (n.op == Op::broadcast_leading) {
    tn::broadcast_leading<T>({n.value, shape}, val(x.index));
  } else {
    tn::broadcast_axis<T>({n.value, shape}, val(x.index), int(n.p0));
  }
  return push(n);
}

template <class T>
Var TapeOf<T>::sum(Var x, int axis) {
  const Node& nx = node(x);
  Node n;
  n.op = Op::sum;
  n.p0 = nx.shape.axis_index(axis);
  n.in[0] = x.index;
  n.shape = nx.shape.without(int(n.p0));
  n.needs_grad = nx.needs_grad;
  n.value = alloc(n.shape.numel());
  tn::sum_axis<T>({n.value, n.shape}, val(x.index), int(n.p0));
  return push(n);
}

template <class T>
Var TapeOf<T>::mean(Var x, int axis) {
  const Node& nx = node(x);
  Node n;
  n.op = Op::mean;
  n.p0 = nx.shape.axis_index(axis);
  n.in[0] = x.index;
  n.shape = nx.shape.without(int(n.p0));
  n.needs_grad = nx.needs_grad;
  n.value = alloc(n.shape.numel());
  tn::mean_axis<T>({n.value, n.shape}, val(x.index), int(n.p0));
  return push(n);
}

template <class T>
Var TapeOf<T>::concat(std::initializer_list<Var> parts, int axis) {
  return concat(std::span<const Var>(parts.begin(), parts.size()), axis);
}

template <class T>
Var TapeOf<T>::concat(std::span<const Var> parts, int axis) {
  core::check(!parts.empty() && parts.size() <= 64, "Tape::concat: needs 1..64 parts");
  const Shape first = node(parts[0]).shape;
  const int ax = first.axis_index(axis);
  Node n;
  n.op = Op::concat;
  n.p0 = ax;
  n.p1 = std::int64_t(extra_inputs_.size());
  n.p2 = std::int64_t(parts.size());
  std::int64_t total = 0;
  View<const T> views[64];
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Node& np = node(parts[i]);
    n.needs_grad = n.needs_grad || np.needs_grad;
    total += np.shape.rank == first.rank ? np.shape[ax] : 0;
    extra_inputs_.push_back(parts[i].index);
    views[i] = val(parts[i].index);
  }
  n.shape = first.with(ax, total);
  n.value = alloc(n.shape.numel());
  tn::concat<T>({n.value, n.shape}, std::span<const View<const T>>(views, parts.size()), ax);
  return push(n);
}

template <class T>
Var TapeOf<T>::slice(Var x, int axis, std::int64_t start, std::int64_t length) {
  const Node& nx = node(x);
  Node n;
  n.op = Op::slice;
  n.p0 = nx.shape.axis_index(axis);
  n.p1 = start;
  n.in[0] = x.index;
  n.shape = nx.shape.with(int(n.p0), length);
  n.needs_grad = nx.needs_grad;
  n.value = alloc(n.shape.numel());
  tn::slice<T>({n.value, n.shape}, val(x.index), int(n.p0), start);
  return push(n);
}

template <class T>
Var TapeOf<T>::gather_rows(Var x, std::span<const std::int64_t> index) {
  const Node& nx = node(x);
  tn::check_shapes(nx.shape.rank >= 1, "Tape::gather_rows", "x needs rank ≥ 1 (x, x)", nx.shape, nx.shape);
  Node n;
  n.op = Op::gather_rows;
  n.p1 = std::int64_t(indices_.size());
  n.p2 = std::int64_t(index.size());
  indices_.insert(indices_.end(), index.begin(), index.end());
  n.in[0] = x.index;
  n.shape = nx.shape.with(0, std::int64_t(index.size()));
  n.needs_grad = nx.needs_grad;
  n.value = alloc(n.shape.numel());
  tn::gather_rows<T>({n.value, n.shape}, val(x.index), index);
  return push(n);
}

template <class T>
Var TapeOf<T>::gather_last(Var x, std::span<const std::int64_t> index) {
  const Node& nx = node(x);
  tn::check_shapes(nx.shape.rank >= 1, "Tape::gather_last", "x needs rank ≥ 1 (x, x)", nx.shape, nx.shape);
  Node n;
  n.op = Op::gather_last;
  n.p1 = std::int64_t(indices_.size());
  n.p2 = std::int64_t(index.size());
  indices_.insert(indices_.end(), index.begin(), index.end());
  n.in[0] = x.index;
  n.shape = nx.shape.without(-1);
  n.needs_grad = nx.needs_grad;
  n.value = alloc(n.shape.numel());
  tn::gather_last<T>({n.value, n.shape}, val(x.index), index);
  return push(n);
}

template <class T>
Var TapeOf<T>::log_softmax(Var x) {
  const Node& nx = node(x);
  Node n;
  n.op = Op::log_softmax;
  n.in[0] = x.index;
  n.shape = nx.shape;
  n.needs_grad = nx.needs_grad;
  n.value = alloc(n.shape.numel());
  tn::log_softmax<T>({n.value, n.shape}, val(x.index));
  return push(n);
}

#define MIMIC_AUTODIFF_OPS(T)                                              \
  template Var TapeOf<T>::binary_op(std::int64_t, Var, Var);               \
  template Var TapeOf<T>::add(Var, Var);                                   \
  template Var TapeOf<T>::sub(Var, Var);                                   \
  template Var TapeOf<T>::mul(Var, Var);                                   \
  template Var TapeOf<T>::div(Var, Var);                                   \
  template Var TapeOf<T>::elementwise(Op, std::int64_t, Var, T, T);        \
  template Var TapeOf<T>::neg(Var);                                        \
  template Var TapeOf<T>::exp(Var);                                        \
  template Var TapeOf<T>::log(Var);                                        \
  template Var TapeOf<T>::tanh(Var);                                       \
  template Var TapeOf<T>::relu(Var);                                       \
  template Var TapeOf<T>::sigmoid(Var);                                    \
  template Var TapeOf<T>::softplus(Var);                                   \
  template Var TapeOf<T>::mish(Var);                                       \
  template Var TapeOf<T>::square(Var);                                     \
  template Var TapeOf<T>::clamp(Var, T, T);                                \
  template Var TapeOf<T>::add_scalar(Var, T);                              \
  template Var TapeOf<T>::mul_scalar(Var, T);                              \
  template Var TapeOf<T>::matmul(Var, Var, Trans, Trans);                  \
  template Var TapeOf<T>::linear(Var, Var, Var);                           \
  template Var TapeOf<T>::transpose(Var);                                  \
  template Var TapeOf<T>::reshape(Var, Shape);                             \
  template Var TapeOf<T>::broadcast(Var, Shape);                           \
  template Var TapeOf<T>::sum(Var, int);                                   \
  template Var TapeOf<T>::mean(Var, int);                                  \
  template Var TapeOf<T>::concat(std::span<const Var>, int);               \
  template Var TapeOf<T>::concat(std::initializer_list<Var>, int);         \
  template Var TapeOf<T>::slice(Var, int, std::int64_t, std::int64_t);     \
  template Var TapeOf<T>::gather_rows(Var, std::span<const std::int64_t>); \
  template Var TapeOf<T>::gather_last(Var, std::span<const std::int64_t>); \
  template Var TapeOf<T>::log_softmax(Var);

MIMIC_AUTODIFF_OPS(float)
MIMIC_AUTODIFF_OPS(double)

}  // namespace mimic::autodiff
