module;
#include <cstdint>
#include <initializer_list>
#include <source_location>
export module mimic.tensor:shape;

export namespace mimic::tensor {

/// Largest supported rank; enough for (batch, channels, length) and batched matrices.
inline constexpr int kMaxRank = 4;

/// A runtime row-major shape of rank 0..4 (rank 0 is a scalar with one element). Plain data:
/// copying it never allocates.
struct Shape {
  std::int64_t dims[kMaxRank] = {0, 0, 0, 0};  // (rank) sizes; entries past rank are unused
  int rank = 0;

  /// The rank-0 (scalar) shape.
  constexpr Shape() = default;
  /// A shape from its sizes, e.g. Shape{batch, 256}; aborts on rank > 4 or a negative size.
  Shape(std::initializer_list<std::int64_t> sizes);

  /// Size along `axis`; a negative axis counts from the end (-1 is the last).
  std::int64_t operator[](int axis) const { return dims[axis_index(axis)]; }
  /// The non-negative index of `axis` (negative counts from the end); aborts when out of range.
  int axis_index(int axis) const;
  /// Number of elements (1 for rank 0).
  std::int64_t numel() const;
  /// Product of the sizes before `axis`.
  std::int64_t outer(int axis) const;
  /// Product of the sizes after `axis`.
  std::int64_t inner(int axis) const;
  /// This shape with the size along `axis` replaced by `size`.
  Shape with(int axis, std::int64_t size) const;
  /// This shape with `axis` removed.
  Shape without(int axis) const;
  /// True when `suffix` equals the trailing suffix.rank sizes of this shape (broadcast rule).
  bool ends_with(const Shape& suffix) const;

  /// Same rank and sizes.
  friend bool operator==(const Shape& a, const Shape& b) {
    if (a.rank != b.rank) return false;
    for (int i = 0; i < a.rank; ++i)
      if (a.dims[i] != b.dims[i]) return false;
    return true;
  }
};

/// A shape printed as "(2, 3)" into a fixed buffer (no allocation), for messages.
struct ShapeText {
  char text[96];  // NUL-terminated
};
/// Formats `shape` as "(d0, d1, ...)".
ShapeText to_text(const Shape& shape);

/// Aborts with "<op>: <what> (a) vs (b)" (via core::fail) unless `ok`. Formats only on failure.
inline void check_shapes(bool ok, const char* op, const char* what, const Shape& a, const Shape& b,
                         std::source_location where = std::source_location::current());
/// The failure path of check_shapes.
[[noreturn]] void fail_shapes(const char* op, const char* what, const Shape& a, const Shape& b,
                              std::source_location where);

inline void check_shapes(bool ok, const char* op, const char* what, const Shape& a, const Shape& b,
                         std::source_location where) {
  if (!ok) [[unlikely]]
    fail_shapes(op, what, a, b, where);
}

}  // namespace mimic::tensor
