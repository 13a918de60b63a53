module;
#include <cstdint>
#include <initializer_list>
#include <span>
#include <vector>
export module mimic.autodiff:tape;

import mimic.tensor;

export namespace mimic::autodiff {

/// Shapes, transpose flags and views are mimic.tensor's.
using tensor::Shape;
/// Transpose flag for matmul.
using tensor::Trans;
/// Non-owning tensor view.
using tensor::View;

/// A handle to one value on a tape: an index plus the tape generation it was made in, so a handle
/// kept across rewind() is caught instead of silently reading another step's value.
struct Var {
  std::int32_t index = -1;       // node index; -1 is "no value" (e.g. an absent bias)
  std::uint32_t generation = 0;  // the tape's rewind count when the node was made
  /// True for a handle that names a node (not the "no value" default).
  bool valid() const { return index >= 0; }
};

/// A tape of coarse tensor ops computed eagerly (define-by-run) and differentiated in reverse.
///
/// Values and gradients live in a chunked arena that rewind() resets without freeing, so a step
/// that builds the same graph as the previous one performs no heap allocation. Views returned by
/// value()/grad() stay valid until the next rewind(). Parameters are leaves that reference external
/// storage (e.g. a ParamSet slab): backward() ADDS their gradients into the given buffers; inputs
/// reference external storage that must stay unchanged until backward() returns. Binary ops
/// broadcast over leading dims (one operand's shape a suffix of the other's). Float tapes compute
/// and accumulate in float. Shape misuse aborts with the op's name and both shapes.
template <class T>
class TapeOf {
 public:
  /// An empty tape; the arena grows on first use.
  TapeOf();
  /// Frees the arena.
  ~TapeOf();
  /// Not copyable (Vars index into this tape).
  TapeOf(const TapeOf&) = delete;
  /// Not copyable.
  TapeOf& operator=(const TapeOf&) = delete;

  /// Forgets every node (invalidating all Vars and views) but keeps all capacity.
  void rewind();

  // ---- leaves ----
  /// A non-differentiable value referencing external storage (no copy).
  Var input(View<const T> value);
  /// A non-differentiable value of `shape` filled with `fill`, stored in the arena.
  Var constant(Shape shape, T fill);
  /// A parameter: value referenced (no copy); backward() does grad += dL/dvalue. An empty grad
  /// view (data == nullptr) makes it a frozen, non-differentiable leaf.
  Var param(View<const T> value, View<T> grad);
  /// A differentiable input whose gradient is kept in the arena and read with grad().
  Var leaf(View<const T> value);

  // ---- elementwise primitives ----
  /// a + b, broadcasting over leading dims.
  Var add(Var a, Var b);
  /// a − b, broadcasting over leading dims.
  Var sub(Var a, Var b);
  /// a · b, broadcasting over leading dims.
  Var mul(Var a, Var b);
  /// a / b, broadcasting over leading dims.
  Var div(Var a, Var b);
  /// −x.
  Var neg(Var x);
  /// eˣ.
  Var exp(Var x);
  /// ln x.
  Var log(Var x);
  /// tanh x.
  Var tanh(Var x);
  /// max(x, 0) (gradient 0 at 0).
  Var relu(Var x);
  /// 1 / (1 + e⁻ˣ).
  Var sigmoid(Var x);
  /// ln(1 + eˣ), computed stably.
  Var softplus(Var x);
  /// x·tanh(softplus(x)).
  Var mish(Var x);
  /// x².
  Var square(Var x);
  /// min(max(x, lo), hi); the gradient passes where lo ≤ x ≤ hi.
  Var clamp(Var x, T lo, T hi);
  /// x + c for a scalar constant c.
  Var add_scalar(Var x, T c);
  /// c·x for a scalar constant c.
  Var mul_scalar(Var x, T c);

  // ---- linear algebra and layout primitives ----
  /// op(a)·op(b): rank 2 × rank 2, or batched rank 3 × rank 3 (or × a shared rank 2).
  Var matmul(Var a, Var b, Trans ta = Trans::no, Trans tb = Trans::no);
  /// x·wᵀ + b for x (…, in), w (out, in) and b (out) or an invalid Var for no bias (one fused op).
  Var linear(Var x, Var w, Var b);
  /// x with its last two axes swapped.
  Var transpose(Var x);
  /// The same elements under `shape` (no copy).
  Var reshape(Var x, Shape shape);
  /// x repeated to `shape`: either x's shape is a trailing suffix of `shape` (leading broadcast)
  /// or it equals `shape` with exactly one axis of size 1.
  Var broadcast(Var x, Shape shape);
  /// Σ over `axis` (the axis is removed).
  Var sum(Var x, int axis);
  /// Mean over `axis` (the axis is removed).
  Var mean(Var x, int axis);
  /// The parts joined along `axis`.
  Var concat(std::span<const Var> parts, int axis);
  /// The parts joined along `axis`.
  Var concat(std::initializer_list<Var> parts, int axis);
  /// x[..., start : start + length, ...] along `axis`.
  Var slice(Var x, int axis, std::int64_t start, std::int64_t length);
  /// Rows x[index[i]] along axis 0 (the index list is copied onto the tape).
  Var gather_rows(Var x, std::span<const std::int64_t> index);
  /// x[r, index[r]] for x (rows, n): one entry per row (the index list is copied onto the tape).
  Var gather_last(Var x, std::span<const std::int64_t> index);
  /// log_softmax along the last axis.
  Var log_softmax(Var x);
  /// conv1d: x (B, Cin, L), w (Cout, Cin, K), bias (Cout) or invalid; PyTorch semantics.
  Var conv1d(Var x, Var w, Var bias, int stride, int padding);
  /// conv_transpose1d: x (B, Cin, L), w (Cin, Cout, K), bias (Cout) or invalid; PyTorch semantics.
  Var conv_transpose1d(Var x, Var w, Var bias, int stride, int padding);
  /// GroupNorm of x (B, C) or (B, C, L) with per-channel gamma/beta (C) (either may be invalid).
  Var group_norm(Var x, int groups, Var gamma, Var beta, T eps = T(1e-5));

  // ---- composites (built from the primitives above; no derivative of their own) ----
  /// Σ of all elements, a scalar (rank 0).
  Var sum_all(Var x);
  /// Mean of all elements, a scalar (rank 0).
  Var mean_all(Var x);
  /// Mean squared error over all elements (F.mse_loss), a scalar.
  Var mse(Var prediction, Var target);
  /// Diagonal Gaussian log-density summed over the last axis:
  /// Σ −(x−μ)²/(2σ²) − ln σ − ½ ln 2π with σ = exp(log_std); log_std may broadcast (e.g. (act)).
  Var gaussian_log_prob(Var x, Var mean, Var log_std);
  /// Categorical log-probability of `classes` (one per row) under logits (rows, n): log_softmax + gather.
  Var categorical_log_prob(Var logits, std::span<const std::int64_t> classes);

  // ---- results ----
  /// Reverse pass from a one-element `loss`: dloss = 1, parameter gradients are ADDED to their
  /// external buffers, leaf gradients land in the arena. Once per graph: a second call before
  /// rewind() aborts (it would add the parameter gradients twice).
  void backward(Var loss);
  /// The value of `v` (valid until rewind()).
  View<const T> value(Var v) const;
  /// The single element of a one-element value (e.g. the loss).
  T item(Var v) const;
  /// The gradient of a differentiable node after backward() (a parameter's is its external buffer).
  View<const T> grad(Var v) const;
  /// The shape of `v`.
  const Shape& shape(Var v) const;
  /// True when `v` holds no NaN or ±Inf: the forward pass's blow-up detector.
  bool finite(Var v) const;
  /// Number of nodes currently on the tape.
  std::int32_t size() const { return static_cast<std::int32_t>(nodes_.size()); }
  /// Elements of arena storage reserved so far (grows during warm-up, then stays fixed).
  std::size_t arena_capacity() const;

 private:
  enum class Op : std::uint8_t {
    input,
    param,
    leaf,
    binary,
    unary,
    clamp,
    add_scalar,
    mul_scalar,
    matmul,
    linear,
    transpose,
    reshape,
    broadcast_leading,
    broadcast_axis,
    sum,
    mean,
    concat,
    slice,
    gather_rows,
    gather_last,
    log_softmax,
    conv1d,
    conv_transpose1d,
    group_norm
  };
  struct Node {
    Op op = Op::input;
    bool needs_grad = false;
    std::int32_t in[3] = {-1, -1, -1};  // input node indices (-1 = none)
    T* value = nullptr;                 // (shape.numel()) in the arena or external storage
    T* grad = nullptr;                  // (shape.numel()) set up by backward()
    Shape shape;
    std::int64_t p0 = 0, p1 = 0, p2 = 0;  // op parameters (axis, start, stride, enum values, ...)
    T s0 = 0, s1 = 0;                     // scalar parameters (bounds, constant, eps)
    T* aux = nullptr;                     // saved tensors (group_norm mean and rstd)
  };
  struct Block {
    std::vector<T> data;
  };

  T* alloc(std::int64_t n);
  Var push(Node node);
  const Node& node(Var v) const;
  View<const T> val(std::int32_t index) const;
  View<T> grad_of(std::int32_t index) const;  // empty when that input needs no gradient
  Var elementwise(Op op, std::int64_t kind, Var x, T s0 = 0, T s1 = 0);
  Var binary_op(std::int64_t kind, Var a, Var b);
  Node conv_node(Op op, Var x, Var w, Var bias, int stride, int padding) const;  // inputs, p0/p1, needs_grad
  void backward_node(const Node& n);
  void backward_binary(const Node& n);
  void backward_matmul(const Node& n);

  std::vector<Node> nodes_;
  std::vector<std::int32_t> extra_inputs_;  // concat inputs, (p0, p1) = (offset, count)
  std::vector<std::int64_t> indices_;       // gather indices, (p0, p1) = (offset, count)
  std::vector<Block> blocks_;
  std::size_t block_ = 0, used_ = 0;  // bump position in blocks_
  std::uint32_t generation_ = 1;
  bool backward_done_ = false;  // one reverse pass per built graph
};

/// The float32 tape used for training.
using Tape = TapeOf<float>;
/// The float64 tape used by the gradient checks.
using TapeD = TapeOf<double>;

}  // namespace mimic::autodiff
