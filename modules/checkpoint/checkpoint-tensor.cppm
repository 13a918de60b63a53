module;
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>
export module mimic.checkpoint:tensor;

export namespace mimic::checkpoint {

/// Element type of a stored tensor. The numeric values are the on-disk codes (never reorder).
enum class DType : std::uint8_t {
  f32 = 1,  ///< IEEE float32, little-endian
  f64 = 2,  ///< IEEE float64, little-endian
  i64 = 3,  ///< signed 64-bit integer, little-endian
  u8 = 4,   ///< unsigned byte (also what NumPy bool arrays become on reading)
};

/// Bytes per element of `dtype` (4, 8, 8, 1).
std::size_t dtype_size(DType dtype);
/// Short name of `dtype`: "f32", "f64", "i64", "u8".
std::string_view dtype_name(DType dtype);
/// True when `code` is one of the DType codes (used to validate file contents).
bool is_valid_dtype_code(std::uint8_t code);

/// "[256, 11]" — the spelling every shape error message uses.
std::string shape_string(std::span<const std::int64_t> shape);
/// Product of the dimensions; 1 for a scalar (rank 0). Dimensions must be >= 0.
std::int64_t shape_numel(std::span<const std::int64_t> shape);

/// A named, typed, row-major array with owning storage: the unit every section of a checkpoint
/// and every .npz/.safetensors member is made of. Generic on purpose: ParamSet slabs, optimiser
/// moments and normalisation statistics all travel as NamedTensors.
struct NamedTensor {
  std::string name;  // unique within its section, e.g. "trunk.0.weight"
  DType dtype = DType::f32;
  std::vector<std::int64_t> shape;  // (rank); empty = scalar
  std::vector<std::byte> data;      // (numel * dtype_size) bytes, row-major, little-endian

  /// A float32 tensor holding a copy of `values`; aborts unless values.size() == numel(shape).
  static NamedTensor from_f32(std::string name, std::vector<std::int64_t> shape, std::span<const float> values);
  /// A float64 tensor holding a copy of `values`; aborts on a size mismatch.
  static NamedTensor from_f64(std::string name, std::vector<std::int64_t> shape, std::span<const double> values);
  /// An int64 tensor holding a copy of `values`; aborts on a size mismatch.
  static NamedTensor from_i64(std::string name, std::vector<std::int64_t> shape, std::span<const std::int64_t> values);
  /// A uint8 tensor holding a copy of `values`; aborts on a size mismatch.
  static NamedTensor from_u8(std::string name, std::vector<std::int64_t> shape, std::span<const std::uint8_t> values);
  /// A zero-filled tensor of the given dtype and shape.
  static NamedTensor zeros(std::string name, DType dtype, std::vector<std::int64_t> shape);

  /// Number of elements (product of shape).
  [[nodiscard]] std::int64_t numel() const;
  /// The elements as float32; aborts unless dtype is f32.
  [[nodiscard]] std::span<const float> f32() const;
  /// Mutable float32 elements; aborts unless dtype is f32.
  [[nodiscard]] std::span<float> f32_mut();
  /// The elements as float64; aborts unless dtype is f64.
  [[nodiscard]] std::span<const double> f64() const;
  /// Mutable float64 elements; aborts unless dtype is f64.
  [[nodiscard]] std::span<double> f64_mut();
  /// The elements as int64; aborts unless dtype is i64.
  [[nodiscard]] std::span<const std::int64_t> i64() const;
  /// The elements as uint8; aborts unless dtype is u8.
  [[nodiscard]] std::span<const std::uint8_t> u8() const;
  /// Copies the elements to float64 whatever the dtype (exact for f32, i64 up to 2^53, u8).
  [[nodiscard]] std::vector<double> to_f64() const;
};

/// Name, dtype and shape of a tensor without its data: what an architecture check compares.
struct TensorSpec {
  std::string name;
  DType dtype = DType::f32;
  std::vector<std::int64_t> shape;  // (rank)
};

/// The spec (name, dtype, shape) of `tensor`.
TensorSpec spec_of(const NamedTensor& tensor);

/// The tensor called `name` in `tensors`, or nullptr.
const NamedTensor* find_tensor(std::span<const NamedTensor> tensors, std::string_view name);

/// Bitwise equality of name, dtype, shape and data.
bool operator==(const NamedTensor& a, const NamedTensor& b);

}  // namespace mimic::checkpoint
