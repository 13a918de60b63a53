module;
#include <hdf5.h>
#include <cstdint>
#include <string>
#include <vector>
module mimic.data;

import mimic.core;
import :h5;

// Attribute half of the HDF5 wrapper: scalar string / integer / float attributes as h5py
// writes them (variable-length UTF-8 str, int64, float64), and fixed-length strings as older
// writers produce.

namespace mimic::data::h5 {

namespace {

herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

core::Expected<Handle> open_scalar_attr(hid_t obj, const std::string& name) {
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!a.valid()) {
    H5Eclear2(H5E_DEFAULT);
    return core::make_error(core::ErrorCode::not_found, "missing attribute '" + name + "'");
  }
  Handle space(H5Aget_space(a.id()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.id()) != 1)
    return core::make_error(core::ErrorCode::corrupt, "attribute '" + name + "' is not a scalar");
  return a;
}

core::Expected<void> replace_attr(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type, const void* v) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(obj, name.c_str(), file_type, space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || H5Awrite(a.id(), mem_type, v) < 0) return h5_error("cannot write attribute '" + name + "'");
  return {};
}

}  // namespace

std::vector<std::string> attribute_names(hid_t obj) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Aiterate2(obj, H5_INDEX_CRT_ORDER, H5_ITER_INC, &idx, collect_attr, &names) < 0) {
    H5Eclear2(H5E_DEFAULT);
    names.clear();
    idx = 0;
    H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr, &names);
  }
  return names;
}

char attribute_class(hid_t obj, const std::string& name) {
  auto a = open_scalar_attr(obj, name);
  if (!a) return '?';
  Handle type(H5Aget_type(a->id()), H5Tclose);
  switch (H5Tget_class(type.id())) {
    case H5T_STRING:
      return 's';
    case H5T_INTEGER:
      return 'i';
    case H5T_FLOAT:
      return 'f';
    default:
      return '?';
  }
}

core::Expected<std::string> read_string_attr(hid_t obj, const std::string& name) {
  auto a = open_scalar_attr(obj, name);
  if (!a) return a.error();
  Handle type(H5Aget_type(a->id()), H5Tclose);
  if (H5Tget_class(type.id()) != H5T_STRING)
    return core::make_error(core::ErrorCode::mismatch, "attribute '" + name + "' is not a string");
  if (H5Tis_variable_str(type.id()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.id(), H5T_VARIABLE);
    H5Tset_cset(mem.id(), H5Tget_cset(type.id()));
    char* p = nullptr;
    if (H5Aread(a->id(), mem.id(), &p) < 0) return h5_error("cannot read attribute '" + name + "'");
    std::string s = p != nullptr ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t size = H5Tget_size(type.id());
  std::vector<char> buf(size + 1, '\0');
  if (H5Aread(a->id(), type.id(), buf.data()) < 0) return h5_error("cannot read attribute '" + name + "'");
  std::string s(buf.data(), size);
  const auto end = s.find('\0');
  if (end != std::string::npos) s.resize(end);
  if (H5Tget_strpad(type.id()) == H5T_STR_SPACEPAD) s.erase(s.find_last_not_of(' ') + 1);
  return s;
}

core::Expected<std::int64_t> read_int_attr(hid_t obj, const std::string& name) {
  auto a = open_scalar_attr(obj, name);
  if (!a) return a.error();
  Handle type(H5Aget_type(a->id()), H5Tclose);
  if (H5Tget_class(type.id()) != H5T_INTEGER)
    return core::make_error(core::ErrorCode::mismatch, "attribute '" + name + "' is not an integer");
  std::int64_t v = 0;
  if (H5Aread(a->id(), H5T_NATIVE_INT64, &v) < 0) return h5_error("cannot read attribute '" + name + "'");
  return v;
}

core::Expected<double> read_float_attr(hid_t obj, const std::string& name) {
  auto a = open_scalar_attr(obj, name);
  if (!a) return a.error();
  Handle type(H5Aget_type(a->id()), H5Tclose);
  const auto cls = H5Tget_class(type.id());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    return core::make_error(core::ErrorCode::mismatch, "attribute '" + name + "' is not a number");
  double v = 0;
  if (H5Aread(a->id(), H5T_NATIVE_DOUBLE, &v) < 0) return h5_error("cannot read attribute '" + name + "'");
  return v;
}

core::Expected<void> write_string_attr(hid_t obj, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.id(), H5T_VARIABLE);
  H5Tset_cset(type.id(), H5T_CSET_UTF8);
  const char* p = value.c_str();
  return replace_attr(obj, name, type.id(), type.id(), &p);
}

core::Expected<void> write_int_attr(hid_t obj, const std::string& name, std::int64_t value) {
  return replace_attr(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

core::Expected<void> write_float_attr(hid_t obj, const std::string& name, double value) {
  return replace_attr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

}  // namespace mimic::data::h5
