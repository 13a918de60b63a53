module;
#include <hdf5.h>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>
module mimic.data;

import mimic.core;
import :h5;

namespace mimic::data::h5 {

namespace {

std::string type_description(hid_t type) {
  const std::size_t size = H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return "integer of " + std::to_string(size) + " bytes";
    case H5T_FLOAT:
      return "float of " + std::to_string(size) + " bytes";
    case H5T_STRING:
      return "string";
    case H5T_ENUM:
      return "enum";
    case H5T_COMPOUND:
      return "compound";
    case H5T_VLEN:
      return "variable-length sequence";
    case H5T_ARRAY:
      return "array type";
    default:
      return "unsupported type";
  }
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

struct Opened {
  Handle dset, type, space;
  std::vector<std::int64_t> shape;
  std::uint64_t numel = 1;
};

core::Expected<Opened> open_dataset(hid_t loc, const std::string& name, std::uint64_t max_elements) {
  Opened o;
  // Open first and ask what the link is only on failure: a name lookup costs as much as the open.
  o.dset = Handle(name.find('/') == std::string::npos ? H5Dopen2(loc, name.c_str(), H5P_DEFAULT) : -1, H5Dclose);
  if (!o.dset.valid()) {
    H5Eclear2(H5E_DEFAULT);
    if (kind_of(loc, name) != Kind::dataset)
      return core::make_error(core::ErrorCode::not_found, "missing dataset '" + name + "'");
    return h5_error("cannot open dataset '" + name + "'");
  }
  o.type = Handle(H5Dget_type(o.dset.id()), H5Tclose);
  o.space = Handle(H5Dget_space(o.dset.id()), H5Sclose);
  if (!o.type.valid() || !o.space.valid()) return h5_error("cannot read the type of '" + name + "'");
  const int rank = H5Sget_simple_extent_ndims(o.space.id());
  if (rank < 0 || rank > 8) return h5_error("'" + name + "' has an unreadable shape");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(o.space.id(), dims.data(), nullptr);
  for (hsize_t d : dims) {
    o.shape.push_back(static_cast<std::int64_t>(d));
    if (d != 0 && o.numel > max_elements / d) {
      return core::make_error(core::ErrorCode::corrupt, "'" + name + "' declares more elements than the file can hold");
    }
    o.numel *= d;
  }
  if (o.numel > max_elements)
    return core::make_error(core::ErrorCode::corrupt, "'" + name + "' declares more elements than the file can hold");
  // The dimensions are checked against the bytes really stored before anything is allocated:
  // unfiltered data must fit its storage, deflated data cannot expand more than ~1032:1.
  const std::uint64_t want = o.numel * H5Tget_size(o.type.id());
  const std::uint64_t stored = H5Dget_storage_size(o.dset.id());
  std::uint64_t bound = std::max<std::uint64_t>(stored, 1u << 20);
  if (want > bound) {  // only then is the (costly) creation property list worth copying
    Handle dcpl(H5Dget_create_plist(o.dset.id()), H5Pclose);
    if (dcpl.valid() && H5Pget_nfilters(dcpl.id()) > 0) bound = stored * 1100 + 4096;
  }
  if (want > bound)
    return core::make_error(core::ErrorCode::corrupt, "'" + name + "' declares shape " + shape_text(o.shape) + " (" +
                                                          std::to_string(want) + " bytes) but stores only " +
                                                          std::to_string(stored) + " bytes (truncated or damaged)");
  return o;
}

herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

herr_t innermost(unsigned n, const H5E_error2_t* e, void* out) {
  auto* s = static_cast<std::string*>(out);
  if (n == 0 && e->desc != nullptr) *s = e->desc;
  return 0;
}

// Object headers carry no timestamps, so the same dataset always gives the same file bytes.
core::Expected<Handle> order_tracking_plist(hid_t cls) {
  Handle p(H5Pcreate(cls), H5Pclose);
  if (!p.valid() || H5Pset_link_creation_order(p.id(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) < 0 ||
      H5Pset_attr_creation_order(p.id(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) < 0 ||
      H5Pset_obj_track_times(p.id(), false) < 0)
    return h5_error("cannot create a property list");
  return p;
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    if (id_ >= 0 && close_ != nullptr) close_(id_);
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

Handle::~Handle() {
  if (id_ >= 0 && close_ != nullptr) close_(id_);
}

void quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::string last_error() {
  std::string s;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &s);
  H5Eclear2(H5E_DEFAULT);
  return s;
}

core::Error h5_error(const std::string& what) {
  const std::string why = last_error();
  return core::make_error(core::ErrorCode::corrupt, why.empty() ? what : what + " (" + why + ")");
}

core::Expected<Handle> open_read(const std::string& path) {
  quiet();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return core::make_error(core::ErrorCode::not_found, "cannot open: No such file or directory");
  if (!std::filesystem::is_regular_file(path, ec)) return core::make_error(core::ErrorCode::io, "not a regular file");
  const htri_t is = H5Fis_hdf5(path.c_str());
  if (is <= 0) {
    last_error();
    return core::make_error(core::ErrorCode::corrupt, "not an HDF5 file (no HDF5 signature)");
  }
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.valid()) return h5_error("cannot open the HDF5 file (damaged or truncated)");
  return f;
}

core::Expected<Handle> create_file(const std::string& path) {
  quiet();
  auto fcpl = order_tracking_plist(H5P_FILE_CREATE);
  if (!fcpl) return fcpl.error();
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl->id(), H5P_DEFAULT), H5Fclose);
  if (!f.valid()) return h5_error("cannot create the HDF5 file");
  return f;
}

core::Expected<Handle> open_group(hid_t loc, const std::string& name) {
  Handle g(name.find('/') == std::string::npos ? H5Gopen2(loc, name.c_str(), H5P_DEFAULT) : -1, H5Gclose);
  if (!g.valid()) {
    H5Eclear2(H5E_DEFAULT);
    if (kind_of(loc, name) != Kind::group)
      return core::make_error(core::ErrorCode::not_found, "missing group '" + name + "'");
    return h5_error("cannot open group '" + name + "'");
  }
  return g;
}

core::Expected<Handle> create_group(hid_t loc, const std::string& name) {
  auto gcpl = order_tracking_plist(H5P_GROUP_CREATE);
  if (!gcpl) return gcpl.error();
  Handle g(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl->id(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) return h5_error("cannot create group '" + name + "'");
  return g;
}

Kind kind_of(hid_t loc, const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos) return Kind::missing;
  if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return Kind::missing;
  }
  // Object info by name reads only the header, unlike H5Oopen, which is most of a read's cost.
  H5O_info_t info;
  if (H5Oget_info_by_name2(loc, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return Kind::other;
  }
  switch (info.type) {
    case H5O_TYPE_GROUP:
      return Kind::group;
    case H5O_TYPE_DATASET:
      return Kind::dataset;
    default:
      return Kind::other;
  }
}

std::vector<std::string> children(hid_t loc) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(loc, H5_INDEX_CRT_ORDER, H5_ITER_INC, &idx, collect_link, &names) < 0) {
    H5Eclear2(H5E_DEFAULT);
    names.clear();
    idx = 0;
    H5Literate(loc, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_link, &names);
  }
  return names;
}

core::Expected<std::vector<std::int64_t>> dataset_shape(hid_t loc, const std::string& name) {
  auto o = open_dataset(loc, name, ~std::uint64_t{0});
  if (!o) return o.error();
  return o->shape;
}

core::Expected<Array> read_numeric(hid_t loc, const std::string& name, bool allow_int, std::uint64_t max_elements) {
  auto o = open_dataset(loc, name, max_elements);
  if (!o) return o.error();
  const H5T_class_t cls = H5Tget_class(o->type.id());
  const std::size_t size = H5Tget_size(o->type.id());
  Array a;
  a.shape = o->shape;
  a.file_bytes = static_cast<int>(size);
  if (cls == H5T_FLOAT && (size == 4 || size == 8)) {
    a.is_float = true;
  } else if (cls == H5T_INTEGER && allow_int) {
    a.is_float = false;
  } else {
    return core::make_error(core::ErrorCode::mismatch, "'" + name + "' has dtype " + type_description(o->type.id()) +
                                                           ", expected float32 or float64");
  }
  a.values.resize(o->numel);
  if (o->numel > 0 && H5Dread(o->dset.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.values.data()) < 0)
    return h5_error("cannot read '" + name + "' (damaged or truncated)");
  return a;
}

core::Expected<Flags> read_flags(hid_t loc, const std::string& name, std::uint64_t max_elements) {
  auto o = open_dataset(loc, name, max_elements);
  if (!o) return o.error();
  Flags f;
  f.shape = o->shape;
  f.values.resize(o->numel);
  const H5T_class_t cls = H5Tget_class(o->type.id());
  if (cls == H5T_ENUM && H5Tget_size(o->type.id()) == 1) {
    // h5py's bool: read the raw enum bytes, then map the TRUE/FALSE members (0/1 when unnamed).
    std::int8_t t = 1, fl = 0;
    H5Tenum_valueof(o->type.id(), "TRUE", &t);
    H5Tenum_valueof(o->type.id(), "FALSE", &fl);
    H5Eclear2(H5E_DEFAULT);
    std::vector<std::int8_t> raw(o->numel);
    if (o->numel > 0 && H5Dread(o->dset.id(), o->type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0)
      return h5_error("cannot read '" + name + "' (damaged or truncated)");
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != t && raw[i] != fl)
        return core::make_error(core::ErrorCode::corrupt,
                                "'" + name + "' holds a value that is neither TRUE nor FALSE");
      f.values[i] = raw[i] == t ? 1 : 0;
    }
    return f;
  }
  if (cls != H5T_INTEGER)
    return core::make_error(core::ErrorCode::mismatch,
                            "'" + name + "' has dtype " + type_description(o->type.id()) + ", expected bool");
  std::vector<std::int64_t> raw(o->numel);
  if (o->numel > 0 && H5Dread(o->dset.id(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0)
    return h5_error("cannot read '" + name + "' (damaged or truncated)");
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] != 0 && raw[i] != 1)
      return core::make_error(core::ErrorCode::corrupt,
                              "'" + name + "' holds " + std::to_string(raw[i]) + ", expected 0 or 1");
    f.values[i] = static_cast<std::uint8_t>(raw[i]);
  }
  return f;
}

core::Expected<void> write_numeric(hid_t loc, const std::string& name, const std::vector<std::int64_t>& shape,
                                   const double* values, int file_bytes) {
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  std::uint64_t numel = 1;
  for (auto d : shape) numel *= static_cast<std::uint64_t>(d);
  Handle space(
      dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
      H5Sclose);
  const hid_t ftype = file_bytes == 4 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl.id(), false);
  Handle d(H5Dcreate2(loc, name.c_str(), ftype, space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) return h5_error("cannot create dataset '" + name + "'");
  if (numel > 0 && H5Dwrite(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values) < 0)
    return h5_error("cannot write dataset '" + name + "'");
  return {};
}

core::Expected<void> write_flags(hid_t loc, const std::string& name, const std::vector<std::uint8_t>& values) {
  Handle type(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
  const std::int8_t f = 0, t = 1;
  H5Tenum_insert(type.id(), "FALSE", &f);
  H5Tenum_insert(type.id(), "TRUE", &t);
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl.id(), false);
  Handle d(H5Dcreate2(loc, name.c_str(), type.id(), space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) return h5_error("cannot create dataset '" + name + "'");
  std::vector<std::int8_t> raw(values.begin(), values.end());
  if (n > 0 && H5Dwrite(d.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0)
    return h5_error("cannot write dataset '" + name + "'");
  return {};
}

}  // namespace mimic::data::h5
