module;
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
module mimic.data;

import mimic.core;
import :h5;

namespace mimic::data {

core::Expected<Format> detect_format(const std::string& path) {
  std::error_code ec;
  const std::string where = "dataset " + path;
  if (std::filesystem::is_directory(path, ec)) return Format::minari;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const bool missing = !std::filesystem::exists(path, ec);
    return core::make_error(missing ? core::ErrorCode::not_found : core::ErrorCode::io,
                            missing ? "cannot open: No such file or directory" : "cannot open")
        .with_context(where);
  }
  char magic[8] = {};
  in.read(magic, sizeof magic);
  if (std::memcmp(magic, "PK", 2) == 0) return Format::npz;
  if (std::memcmp(magic, "\x89HDF\r\n\x1a\n", 8) != 0)
    return core::make_error(core::ErrorCode::unsupported,
                            "not an HDF5 file, .npz archive or Minari directory (unrecognised first bytes)")
        .with_context(where);
  auto file = h5::open_read(path);
  if (!file) return file.error().with_context(where);
  return h5::kind_of(file->id(), "observations") == h5::Kind::dataset ? Format::d4rl : Format::minari;
}

core::Expected<Dataset> read_dataset(const std::string& path, const ReadOptions& options) {
  auto format = detect_format(path);
  if (!format) return format.error();
  switch (*format) {
    case Format::minari:
      return read_minari(path, options);
    case Format::d4rl:
      return read_d4rl(path);
    case Format::npz:
      return read_npz_dataset(path);
  }
  return core::make_error(core::ErrorCode::unsupported, "unknown format").with_context("dataset " + path);
}

}  // namespace mimic::data
