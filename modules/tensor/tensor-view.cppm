module;
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>
export module mimic.tensor:view;

import mimic.core;
import :shape;

export namespace mimic::tensor {

/// A non-owning, contiguous, row-major view of `shape.numel()` elements at `data`. `T` may be
/// const. Views are cheap values; they never allocate and never own.
template <class T>
struct View {
  T* data = nullptr;  // (shape.numel())
  Shape shape;

  /// An empty view (data == nullptr, rank 0): "no tensor" for optional kernel arguments.
  constexpr View() = default;
  /// A view of `shape.numel()` elements starting at `data`.
  constexpr View(T* first, Shape s) : data(first), shape(s) {}
  /// Implicit conversion from a mutable to a const view.
  template <class U>
    requires(std::is_same_v<const U, T> && !std::is_same_v<U, T>)
  constexpr View(View<U> other) : data(other.data), shape(other.shape) {}

  /// Number of elements.
  std::int64_t numel() const { return shape.numel(); }
  /// Size along `axis` (negative counts from the end).
  std::int64_t size(int axis) const { return shape[axis]; }
  /// Rank of the shape.
  int rank() const { return shape.rank; }
  /// The elements as a span.
  std::span<T> span() const { return {data, static_cast<std::size_t>(numel())}; }
  /// Flat element access (unchecked).
  T& operator[](std::int64_t flat) const { return data[flat]; }
  /// The same elements under another shape with the same number of elements.
  View reshape(Shape s) const {
    check_shapes(s.numel() == numel(), "View::reshape", "element count differs", shape, s);
    return {data, s};
  }
  /// Sub-tensor `i` along axis 0 (rank drops by one).
  View row(std::int64_t i) const {
    core::check(shape.rank >= 1 && i >= 0 && i < shape.dims[0], "View::row: index out of range");
    return {data + i * shape.inner(0), shape.without(0)};
  }
  /// Rows [start, start + count) along axis 0 (still contiguous).
  View rows(std::int64_t start, std::int64_t count) const {
    core::check(shape.rank >= 1 && start >= 0 && count >= 0 && start + count <= shape.dims[0],
                "View::rows: range out of bounds");
    return {data + start * shape.inner(0), shape.with(0, count)};
  }
};

/// A const-view kernel parameter that takes no part in template deduction: kernels deduce T from
/// their mutable output and accept mutable views (or tensors' views) as inputs.
template <class T>
using In = std::type_identity_t<View<const T>>;

/// An owning, contiguous, row-major tensor. Resizing keeps capacity, so a tensor reused with the
/// same or a smaller shape never reallocates.
template <class T>
class TensorOf {
 public:
  /// An empty tensor (rank 0, no storage).
  TensorOf() = default;
  /// A tensor of `shape` with every element `fill`.
  explicit TensorOf(Shape shape, T fill = T(0)) : data_(static_cast<std::size_t>(shape.numel()), fill), shape_(shape) {}
  /// A tensor of `shape` holding a copy of `values` (sizes must match).
  TensorOf(Shape shape, std::span<const T> values) : data_(values.begin(), values.end()), shape_(shape) {
    check_shapes(std::int64_t(values.size()) == shape.numel(), "Tensor", "value count differs from shape",
                 Shape{std::int64_t(values.size())}, shape);
  }

  /// Changes the shape; contents are unspecified afterwards (kept where the size allows).
  void resize(Shape shape) {
    data_.resize(static_cast<std::size_t>(shape.numel()));
    shape_ = shape;
  }
  /// A mutable view of all elements.
  View<T> view() { return {data_.data(), shape_}; }
  /// A const view of all elements.
  View<const T> view() const { return {data_.data(), shape_}; }
  /// Implicit mutable view of all elements.
  operator View<T>() { return view(); }
  /// Implicit const view of all elements.
  operator View<const T>() const { return view(); }

  /// First element (row-major storage).
  T* data() { return data_.data(); }
  /// First element (row-major storage).
  const T* data() const { return data_.data(); }
  /// The current shape.
  const Shape& shape() const { return shape_; }
  /// Number of elements.
  std::int64_t numel() const { return shape_.numel(); }
  /// Size along `axis` (negative counts from the end).
  std::int64_t size(int axis) const { return shape_[axis]; }
  /// The elements as a span.
  std::span<T> span() { return {data_.data(), data_.size()}; }
  /// The elements as a span.
  std::span<const T> span() const { return {data_.data(), data_.size()}; }
  /// Flat element access.
  T& operator[](std::int64_t flat) { return data_[static_cast<std::size_t>(flat)]; }
  /// Flat element access.
  const T& operator[](std::int64_t flat) const { return data_[static_cast<std::size_t>(flat)]; }

 private:
  std::vector<T> data_;  // (shape_.numel())
  Shape shape_;
};

/// The float32 tensor everything trains with.
using Tensor = TensorOf<float>;
/// The float64 tensor the gradient checks use.
using TensorD = TensorOf<double>;
/// Mutable float32 view.
using ViewF = View<float>;
/// Const float32 view.
using CViewF = View<const float>;

}  // namespace mimic::tensor
