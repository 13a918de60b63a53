module;
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <source_location>
module mimic.tensor;

import mimic.core;

namespace mimic::tensor {

Shape::Shape(std::initializer_list<std::int64_t> sizes) {
  core::check(sizes.size() <= kMaxRank, "Shape: rank above 4");
  for (std::int64_t s : sizes) {
    core::check(s >= 0, "Shape: negative size");
    dims[rank++] = s;
  }
}

int Shape::axis_index(int axis) const {
  const int a = axis < 0 ? axis + rank : axis;
  core::check(a >= 0 && a < rank, "Shape: axis out of range");
  return a;
}

std::int64_t Shape::numel() const {
  std::int64_t n = 1;
  for (int i = 0; i < rank; ++i) n *= dims[i];
  return n;
}

std::int64_t Shape::outer(int axis) const {
  std::int64_t n = 1;
  for (int i = 0; i < axis_index(axis); ++i) n *= dims[i];
  return n;
}

std::int64_t Shape::inner(int axis) const {
  std::int64_t n = 1;
  for (int i = axis_index(axis) + 1; i < rank; ++i) n *= dims[i];
  return n;
}

Shape Shape::with(int axis, std::int64_t size) const {
  Shape s = *this;
  s.dims[axis_index(axis)] = size;
  return s;
}

Shape Shape::without(int axis) const {
  const int a = axis_index(axis);
  Shape s;
  for (int i = 0; i < rank; ++i)
    if (i != a) s.dims[s.rank++] = dims[i];
  return s;
}

bool Shape::ends_with(const Shape& suffix) const {
  if (suffix.rank > rank) return false;
  for (int i = 0; i < suffix.rank; ++i)
    if (dims[rank - suffix.rank + i] != suffix.dims[i]) return false;
  return true;
}

ShapeText to_text(const Shape& shape) {
  ShapeText t{};
  int pos = std::snprintf(t.text, sizeof t.text, "(");
  for (int i = 0; i < shape.rank; ++i)
    pos += std::snprintf(t.text + pos, sizeof t.text - pos, i == 0 ? "%lld" : ", %lld",
                         static_cast<long long>(shape.dims[i]));
  std::snprintf(t.text + pos, sizeof t.text - pos, ")");
  return t;
}

void fail_shapes(const char* op, const char* what, const Shape& a, const Shape& b, std::source_location where) {
  char msg[320];
  std::snprintf(msg, sizeof msg, "%s: %s %s vs %s", op, what, to_text(a).text, to_text(b).text);
  core::fail(msg, where);
}

}  // namespace mimic::tensor
