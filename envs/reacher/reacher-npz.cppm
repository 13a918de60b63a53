module;
#include <cstdint>
#include <string>
#include <vector>
export module mimic.envs.reacher:npz;
import mimic.core;

export namespace mimic::envs::reacher {

/// One array of an .npz archive, converted to double.
struct NpyArray {
  std::string name;                 // entry name without ".npy"
  std::string dtype;                // NumPy descr, e.g. "<f4"
  std::vector<std::int64_t> shape;  // C order
  std::vector<double> values;       // (prod(shape)) row-major
};

/// Reads an uncompressed (np.savez) archive of little-endian float32/float64/int64 C-order
/// arrays, the format of the course files in tests/testdata/course. Errors (missing file,
/// compressed entry, unsupported dtype, truncation) name the file and the entry.
core::Expected<std::vector<NpyArray>> read_npz(const std::string& path);

/// The array called `name` in `arrays`, or nullptr.
const NpyArray* find_array(const std::vector<NpyArray>& arrays, const std::string& name);

}  // namespace mimic::envs::reacher
