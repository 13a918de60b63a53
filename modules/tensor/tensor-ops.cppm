module;
#include <cstdint>
#include <span>
export module mimic.tensor:ops;

import :shape;
import :view;
import :gemm;

// Kernels over views, outputs first (llm.c style). Forward kernels overwrite their output unless
// they take `accumulate`; *_backward kernels ADD into their d-prefixed gradient outputs. Every
// kernel is instantiated for float and double; float kernels compute and accumulate in float.
// Shape misuse aborts through check_shapes with the op's name and both shapes.
export namespace mimic::tensor {

/// Elementwise binary operations.
enum class Binary { add, sub, mul, div, max, min };

/// Elementwise unary operations. softplus(x) = ln(1 + eˣ) (computed stably); mish(x) =
/// x·tanh(softplus(x)); relu'(0) = 0 as in PyTorch.
enum class Unary { neg, exp, log, tanh, relu, sigmoid, softplus, mish, square, sqrt, abs };

/// out = a ∘ b. Broadcasting over leading dims: a's and b's shapes are each either out's shape or
/// a trailing suffix of it (e.g. a bias (n) against (batch, n)).
template <class T>
void binary(Binary op, View<T> out, In<T> a, In<T> b);
/// out = a + b (broadcasting as in binary).
template <class T>
void add(View<T> out, In<T> a, In<T> b);
/// out = a − b (broadcasting as in binary).
template <class T>
void sub(View<T> out, In<T> a, In<T> b);
/// out = a · b (broadcasting as in binary).
template <class T>
void mul(View<T> out, In<T> a, In<T> b);
/// out = a / b (broadcasting as in binary).
template <class T>
void div(View<T> out, In<T> a, In<T> b);

/// out = f(x); out may alias x.
template <class T>
void unary(Unary op, View<T> out, In<T> x);
/// dx += dy · f'(x), given x and y = f(x) (either may be the one the rule needs; both are read).
template <class T>
void unary_backward(Unary op, View<T> dx, In<T> x, In<T> y, In<T> dy);

/// out = min(max(x, lo), hi).
template <class T>
void clamp(View<T> out, In<T> x, T lo, T hi);
/// dx += dy where lo ≤ x ≤ hi (PyTorch passes the gradient at the bounds), else 0.
template <class T>
void clamp_backward(View<T> dx, In<T> x, In<T> dy, T lo, T hi);

/// out = alpha·x + beta·out (beta == 0 ignores out's contents).
template <class T>
void axpby(View<T> out, T alpha, In<T> x, T beta);
/// out = x + c.
template <class T>
void add_scalar(View<T> out, In<T> x, T c);
/// Every element of out = value.
template <class T>
void fill(View<T> out, T value);
/// out = x (same element count; shapes may differ, i.e. a reshape copy).
template <class T>
void copy(View<T> out, In<T> x);
/// True when no element is NaN or ±Inf (the caller's NaN/Inf detector for forward passes).
template <class T>
bool all_finite(View<const T> x);

/// Σ of all elements, accumulated in T in a fixed order (deterministic).
template <class T>
T sum_all(View<const T> x);
/// out = Σ over `axis` of x (out has x's shape with that axis removed or set to 1);
/// `accumulate` adds into out instead.
template <class T>
void sum_axis(View<T> out, In<T> x, int axis, bool accumulate = false);
/// out = mean over `axis` of x (shapes as in sum_axis).
template <class T>
void mean_axis(View<T> out, In<T> x, int axis, bool accumulate = false);
/// out = max over `axis` of x (shapes as in sum_axis).
template <class T>
void max_axis(View<T> out, In<T> x, int axis);
/// out = x repeated along `axis` (x has out's shape with that axis removed or 1), times `scale`;
/// `accumulate` adds into out. The backward of sum_axis (scale 1) and mean_axis (1/n).
template <class T>
void broadcast_axis(View<T> out, In<T> x, int axis, T scale = T(1), bool accumulate = false);
/// out = x summed over the leading dims that out lacks (out's shape is a suffix of x's);
/// `accumulate` adds into out. The backward of broadcasting in binary().
template <class T>
void reduce_leading(View<T> out, In<T> x, bool accumulate = false);
/// out = x broadcast over leading dims (x's shape is a suffix of out's); `accumulate` adds.
template <class T>
void broadcast_leading(View<T> out, In<T> x, bool accumulate = false);

/// out (m x n) = op(a)·op(b) (+ out when accumulate), all rank 2.
template <class T>
void matmul(View<T> out, In<T> a, In<T> b, Trans ta = Trans::no, Trans tb = Trans::no, bool accumulate = false);
/// Batched: out (batch, m, n) = op(a[i])·op(b[i]) for a (batch, ., .) and b (batch, ., .) or a
/// shared rank-2 b; (+ out when accumulate).
template <class T>
void bmm(View<T> out, In<T> a, In<T> b, Trans ta = Trans::no, Trans tb = Trans::no, bool accumulate = false);
/// out (batch, n) = x (batch, k) · wᵀ (w is (n, k), PyTorch's Linear layout) + bias (n); bias may
/// be empty (data == nullptr).
template <class T>
void linear(View<T> out, In<T> x, In<T> w, In<T> bias);

/// out = x with its last two axes swapped (rank 2, 3 or 4); `accumulate` adds into out.
template <class T>
void transpose(View<T> out, In<T> x, bool accumulate = false);
/// out = the parts joined along `axis`; every other size must agree.
template <class T>
void concat(View<T> out, std::span<const In<T>> parts, int axis);
/// out = x[..., start : start + out.size(axis), ...] along `axis`; `accumulate` adds into out.
template <class T>
void slice(View<T> out, In<T> x, int axis, std::int64_t start, bool accumulate = false);
/// dx[..., start : start + dy.size(axis), ...] += dy along `axis` (backward of slice and concat).
template <class T>
void slice_backward(View<T> dx, In<T> dy, int axis, std::int64_t start);
/// out[i] = x[index[i]] along axis 0 (rows of any rank), e.g. a minibatch from a dataset.
template <class T>
void gather_rows(View<T> out, In<T> x, std::span<const std::int64_t> index);
/// dx[index[i]] += dy[i] along axis 0 (repeated indices accumulate in order).
template <class T>
void gather_rows_backward(View<T> dx, In<T> dy, std::span<const std::int64_t> index);
/// out[r] = x[r, index[r]] for x (rows, n) and out (rows): PyTorch's gather on the last axis.
template <class T>
void gather_last(View<T> out, In<T> x, std::span<const std::int64_t> index);
/// dx[r, index[r]] += dy[r].
template <class T>
void gather_last_backward(View<T> dx, In<T> dy, std::span<const std::int64_t> index);

/// out = log_softmax(x) along the last axis (max-shifted, so large logits are safe).
template <class T>
void log_softmax(View<T> out, In<T> x);
/// dx += dy − softmax(x)·Σdy along the last axis, given y = log_softmax(x).
template <class T>
void log_softmax_backward(View<T> dx, In<T> y, In<T> dy);

}  // namespace mimic::tensor
