module;
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
module mimic.autodiff;

import mimic.core;
import mimic.tensor;

// The convolution and normalisation primitives, and the composites. A composite is only a
// sequence of primitive calls: its gradient comes from theirs, so it needs no rule (and no test of
// a rule) of its own beyond the end-to-end gradient check.

namespace mimic::autodiff {

namespace tn = mimic::tensor;

// The part both convolutions share: inputs x, w and the optional bias, stride and padding in
// p0/p1, and a gradient wherever one input needs it. The caller sets the shape and the value.
template <class T>
auto TapeOf<T>::conv_node(Op op, Var x, Var w, Var bias, int stride, int padding) const -> Node {
  Node n;
  n.op = op;
  n.in[0] = x.index;
  n.in[1] = w.index;
  n.in[2] = bias.valid() ? bias.index : -1;
  n.p0 = stride;
  n.p1 = padding;
  n.needs_grad = node(x).needs_grad || node(w).needs_grad || (bias.valid() && node(bias).needs_grad);
  return n;
}

template <class T>
Var TapeOf<T>::conv1d(Var x, Var w, Var bias, int stride, int padding) {
  const Node& nx = node(x);
  const Node& nw = node(w);
  tn::check_shapes(nx.shape.rank == 3 && nw.shape.rank == 3, "Tape::conv1d", "needs x (B, C, L) and w (O, C, K) (x, w)",
                   nx.shape, nw.shape);
  Node n = conv_node(Op::conv1d, x, w, bias, stride, padding);
  n.shape = Shape{nx.shape[0], nw.shape[0], tn::conv1d_out_length(nx.shape[2], nw.shape[2], stride, padding)};
  n.value = alloc(n.shape.numel());
  tn::conv1d_forward<T>({n.value, n.shape}, val(x.index), val(w.index),
                        bias.valid() ? val(bias.index) : View<const T>{}, stride, padding);
  return push(n);
}

template <class T>
Var TapeOf<T>::conv_transpose1d(Var x, Var w, Var bias, int stride, int padding) {
  const Node& nx = node(x);
  const Node& nw = node(w);
  tn::check_shapes(nx.shape.rank == 3 && nw.shape.rank == 3, "Tape::conv_transpose1d",
                   "needs x (B, C, L) and w (C, O, K) (x, w)", nx.shape, nw.shape);
  Node n = conv_node(Op::conv_transpose1d, x, w, bias, stride, padding);
  n.shape = Shape{nx.shape[0], nw.shape[1], tn::conv_transpose1d_out_length(nx.shape[2], nw.shape[2], stride, padding)};
  n.value = alloc(n.shape.numel());
  tn::conv_transpose1d_forward<T>({n.value, n.shape}, val(x.index), val(w.index),
                                  bias.valid() ? val(bias.index) : View<const T>{}, stride, padding);
  return push(n);
}

template <class T>
Var TapeOf<T>::group_norm(Var x, int groups, Var gamma, Var beta, T eps) {
  const Node& nx = node(x);
  tn::check_shapes(nx.shape.rank >= 2, "Tape::group_norm", "needs x (B, C) or (B, C, L) (x, x)", nx.shape, nx.shape);
  Node n;
  n.op = Op::group_norm;
  n.in[0] = x.index;
  n.in[1] = gamma.valid() ? gamma.index : -1;
  n.in[2] = beta.valid() ? beta.index : -1;
  n.p0 = groups;
  n.s0 = eps;
  n.shape = nx.shape;
  n.needs_grad = nx.needs_grad || (gamma.valid() && node(gamma).needs_grad) || (beta.valid() && node(beta).needs_grad);
  n.value = alloc(n.shape.numel());
  const Shape stats{nx.shape[0], groups};
  n.aux = alloc(2 * stats.numel());  // mean, then rstd
  tn::group_norm_forward<T>({n.value, n.shape}, {n.aux, stats}, {n.aux + stats.numel(), stats}, val(x.index),
                            gamma.valid() ? val(gamma.index) : View<const T>{},
                            beta.valid() ? val(beta.index) : View<const T>{}, groups, eps);
  return push(n);
}

template <class T>
Var TapeOf<T>::sum_all(Var x) {
  return sum(reshape(x, Shape{shape(x).numel()}), 0);
}

template <class T>
Var TapeOf<T>::mean_all(Var x) {
  return mean(reshape(x, Shape{shape(x).numel()}), 0);
}

template <class T>
Var TapeOf<T>::mse(Var prediction, Var target) {
  tn::check_shapes(shape(prediction) == shape(target), "Tape::mse", "prediction and target differ", shape(prediction),
                   shape(target));
  return mean_all(square(sub(prediction, target)));
}

template <class T>
Var TapeOf<T>::gaussian_log_prob(Var x, Var mean, Var log_std) {
  // −½·((x − μ)·e^{−log σ})² − log σ − ½ ln 2π, summed over the last axis.
  const T half_log_2pi = T(0.5 * std::log(2.0 * std::numbers::pi));
  const Var z = mul(sub(x, mean), exp(neg(log_std)));
  const Var per_dim = add_scalar(sub(mul_scalar(square(z), T(-0.5)), log_std), -half_log_2pi);
  return sum(per_dim, -1);
}

template <class T>
Var TapeOf<T>::categorical_log_prob(Var logits, std::span<const std::int64_t> classes) {
  return gather_last(log_softmax(logits), classes);
}

#define MIMIC_AUTODIFF_COMPOSITE(T)                                  \
  template Var TapeOf<T>::conv1d(Var, Var, Var, int, int);           \
  template Var TapeOf<T>::conv_transpose1d(Var, Var, Var, int, int); \
  template Var TapeOf<T>::group_norm(Var, int, Var, Var, T);         \
  template Var TapeOf<T>::sum_all(Var);                              \
  template Var TapeOf<T>::mean_all(Var);                             \
  template Var TapeOf<T>::mse(Var, Var);                             \
  template Var TapeOf<T>::gaussian_log_prob(Var, Var, Var);          \
  template Var TapeOf<T>::categorical_log_prob(Var, std::span<const std::int64_t>);

MIMIC_AUTODIFF_COMPOSITE(float)
MIMIC_AUTODIFF_COMPOSITE(double)

}  // namespace mimic::autodiff
