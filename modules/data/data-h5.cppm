module;
#include <hdf5.h>
#include <cstdint>
#include <string>
#include <vector>
// Internal partition: the one place the HDF5 C API is wrapped. Not exported; no H5 type leaves
// mimic.data. Every function reports failures as core::Expected with the HDF5 object path.
module mimic.data:h5;

import mimic.core;

namespace mimic::data::h5 {

/// An HDF5 identifier (file, group, dataset); the alias lets other units of mimic.data name it
/// without including hdf5.h.
using Id = hid_t;

/// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle();
  [[nodiscard]] hid_t id() const { return id_; }
  [[nodiscard]] bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

/// An n-d numeric array read from a dataset, converted to double.
struct Array {
  std::vector<std::int64_t> shape;  // (rank)
  std::vector<double> values;       // (numel)
  bool is_float = true;             // false: the file held integers
  int file_bytes = 8;               // element size in the file (4 = float32)
};

/// An n-d array of 0/1 flags read from an HDF5 bool enum (h5py) or an integer dataset.
struct Flags {
  std::vector<std::int64_t> shape;   // (rank)
  std::vector<std::uint8_t> values;  // (numel) 0 or 1
};

/// What a link in a group points to.
enum class Kind { missing, group, dataset, other };

/// Silences HDF5's automatic error printing on this thread (errors come back as values).
void quiet();
/// The innermost message on HDF5's error stack, or "" (then clears the stack).
std::string last_error();
/// A corrupt-data error: `what`, plus the innermost HDF5 message in parentheses when there is one.
core::Error h5_error(const std::string& what);

/// Opens an existing file read-only; fails with a clear line for non-HDF5 or damaged files.
core::Expected<Handle> open_read(const std::string& path);
/// Creates (truncates) a file whose root group tracks creation order, like h5py track_order=True.
core::Expected<Handle> create_file(const std::string& path);
/// Opens a child group.
core::Expected<Handle> open_group(hid_t loc, const std::string& name);
/// Creates a child group that tracks link and attribute creation order.
core::Expected<Handle> create_group(hid_t loc, const std::string& name);
/// What `name` is inside `loc` (missing when there is no such link).
Kind kind_of(hid_t loc, const std::string& name);
/// Child link names, in creation order when tracked, else by name.
std::vector<std::string> children(hid_t loc);
/// The dimensions of a dataset.
core::Expected<std::vector<std::int64_t>> dataset_shape(hid_t loc, const std::string& name);

/// Reads a float (or, with allow_int, integer) dataset. `max_elements` bounds the allocation.
core::Expected<Array> read_numeric(hid_t loc, const std::string& name, bool allow_int, std::uint64_t max_elements);
/// Reads a bool-enum or integer 0/1 dataset.
core::Expected<Flags> read_flags(hid_t loc, const std::string& name, std::uint64_t max_elements);

/// Writes a float dataset with the given shape; `file_bytes` 4 or 8 selects float32/float64.
core::Expected<void> write_numeric(hid_t loc, const std::string& name, const std::vector<std::int64_t>& shape,
                                   const double* values, int file_bytes);
/// Writes a 1-d bool dataset as h5py does: an enum over int8 {FALSE = 0, TRUE = 1}.
core::Expected<void> write_flags(hid_t loc, const std::string& name, const std::vector<std::uint8_t>& values);

/// Attribute names of an object, in creation order when tracked.
std::vector<std::string> attribute_names(hid_t obj);
/// The class of an attribute: 's' string, 'i' integer, 'f' float, '?' anything else or non-scalar.
char attribute_class(hid_t obj, const std::string& name);
/// Reads a scalar string attribute (fixed or variable length).
core::Expected<std::string> read_string_attr(hid_t obj, const std::string& name);
/// Reads a scalar integer attribute.
core::Expected<std::int64_t> read_int_attr(hid_t obj, const std::string& name);
/// Reads a scalar float (or integer) attribute as double.
core::Expected<double> read_float_attr(hid_t obj, const std::string& name);
/// Writes a scalar variable-length UTF-8 string attribute (h5py's str).
core::Expected<void> write_string_attr(hid_t obj, const std::string& name, const std::string& value);
/// Writes a scalar int64 attribute.
core::Expected<void> write_int_attr(hid_t obj, const std::string& name, std::int64_t value);
/// Writes a scalar float64 attribute.
core::Expected<void> write_float_attr(hid_t obj, const std::string& name, double value);

}  // namespace mimic::data::h5
