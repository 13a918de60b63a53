module;
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
module mimic.checkpoint;

import mimic.core;

namespace mimic::checkpoint {

std::size_t dtype_size(DType dtype) {
  switch (dtype) {
    case DType::f32:
      return 4;
    case DType::f64:
      return 8;
    case DType::i64:
      return 8;
    case DType::u8:
      return 1;
  }
  core::fail("dtype_size: invalid dtype");
}

std::string_view dtype_name(DType dtype) {
  switch (dtype) {
    case DType::f32:
      return "f32";
    case DType::f64:
      return "f64";
    case DType::i64:
      return "i64";
    case DType::u8:
      return "u8";
  }
  return "invalid";
}

bool is_valid_dtype_code(std::uint8_t code) { return code >= 1 && code <= 4; }

std::string shape_string(std::span<const std::int64_t> shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(shape[i]);
  }
  out += "]";
  return out;
}

std::int64_t shape_numel(std::span<const std::int64_t> shape) {
  std::int64_t n = 1;
  for (std::int64_t d : shape) {
    core::check(d >= 0, "shape_numel: negative dimension");
    core::check(d == 0 || n <= std::numeric_limits<std::int64_t>::max() / d, "shape_numel: overflow");
    n *= d;
  }
  return n;
}

namespace {

NamedTensor make(std::string name, DType dtype, std::vector<std::int64_t> shape, const void* values,
                 std::size_t count) {
  NamedTensor t;
  t.name = std::move(name);
  t.dtype = dtype;
  t.shape = std::move(shape);
  core::check(static_cast<std::int64_t>(count) == shape_numel(t.shape),
              "NamedTensor: value count does not match the shape of '" + t.name + "' " + shape_string(t.shape));
  t.data.resize(count * dtype_size(dtype));
  if (count > 0) std::memcpy(t.data.data(), values, t.data.size());
  return t;
}

void require(const NamedTensor& t, DType want) {
  core::check(t.dtype == want, "NamedTensor '" + t.name + "' is " + std::string(dtype_name(t.dtype)) +
                                   ", accessed as " + std::string(dtype_name(want)));
  core::check(t.data.size() == static_cast<std::size_t>(t.numel()) * dtype_size(want),
              "NamedTensor '" + t.name + "': data size does not match its shape");
}

}  // namespace

NamedTensor NamedTensor::from_f32(std::string name, std::vector<std::int64_t> shape, std::span<const float> values) {
  return make(std::move(name), DType::f32, std::move(shape), values.data(), values.size());
}
NamedTensor NamedTensor::from_f64(std::string name, std::vector<std::int64_t> shape, std::span<const double> values) {
  return make(std::move(name), DType::f64, std::move(shape), values.data(), values.size());
}
NamedTensor NamedTensor::from_i64(std::string name, std::vector<std::int64_t> shape,
                                  std::span<const std::int64_t> values) {
  return make(std::move(name), DType::i64, std::move(shape), values.data(), values.size());
}
NamedTensor NamedTensor::from_u8(std::string name, std::vector<std::int64_t> shape,
                                 std::span<const std::uint8_t> values) {
  return make(std::move(name), DType::u8, std::move(shape), values.data(), values.size());
}
NamedTensor NamedTensor::zeros(std::string name, DType dtype, std::vector<std::int64_t> shape) {
  NamedTensor t;
  t.name = std::move(name);
  t.dtype = dtype;
  t.shape = std::move(shape);
  t.data.assign(static_cast<std::size_t>(shape_numel(t.shape)) * dtype_size(dtype), std::byte{0});
  return t;
}

std::int64_t NamedTensor::numel() const { return shape_numel(shape); }

// The storage comes from operator new (aligned for any scalar), and memcpy/byte writes create
// the element objects implicitly, so viewing it as the element type is well defined.
std::span<const float> NamedTensor::f32() const {
  require(*this, DType::f32);
  return {reinterpret_cast<const float*>(data.data()), data.size() / 4};
}
std::span<float> NamedTensor::f32_mut() {
  require(*this, DType::f32);
  return {reinterpret_cast<float*>(data.data()), data.size() / 4};
}
std::span<const double> NamedTensor::f64() const {
  require(*this, DType::f64);
  return {reinterpret_cast<const double*>(data.data()), data.size() / 8};
}
std::span<double> NamedTensor::f64_mut() {
  require(*this, DType::f64);
  return {reinterpret_cast<double*>(data.data()), data.size() / 8};
}
std::span<const std::int64_t> NamedTensor::i64() const {
  require(*this, DType::i64);
  return {reinterpret_cast<const std::int64_t*>(data.data()), data.size() / 8};
}
std::span<const std::uint8_t> NamedTensor::u8() const {
  require(*this, DType::u8);
  return {reinterpret_cast<const std::uint8_t*>(data.data()), data.size()};
}

std::vector<double> NamedTensor::to_f64() const {
  std::vector<double> out;
  switch (dtype) {
    case DType::f32:
      for (float v : f32()) out.push_back(v);
      break;
    case DType::f64:
      out.assign(f64().begin(), f64().end());
      break;
    case DType::i64:
      for (std::int64_t v : i64()) out.push_back(static_cast<double>(v));
      break;
    case DType::u8:
      for (std::uint8_t v : u8()) out.push_back(v);
      break;
  }
  return out;
}

TensorSpec spec_of(const NamedTensor& tensor) { return {tensor.name, tensor.dtype, tensor.shape}; }

const NamedTensor* find_tensor(std::span<const NamedTensor> tensors, std::string_view name) {
  for (const auto& t : tensors) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

bool operator==(const NamedTensor& a, const NamedTensor& b) {
  return a.name == b.name && a.dtype == b.dtype && a.shape == b.shape && a.data == b.data;
}

}  // namespace mimic::checkpoint
