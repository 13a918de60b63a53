module;
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>
module mimic.envs.reacher;
import mimic.core;

namespace mimic::envs::reacher {
namespace {

std::uint32_t u16(const std::string& b, std::size_t at) {
  return static_cast<std::uint8_t>(b[at]) | (static_cast<std::uint32_t>(static_cast<std::uint8_t>(b[at + 1])) << 8);
}
std::uint32_t u32(const std::string& b, std::size_t at) { return u16(b, at) | (u16(b, at + 2) << 16); }

core::Error corrupt(const std::string& path, const std::string& what) {
  return core::make_error(core::ErrorCode::corrupt, what).with_context("npz " + path);
}

// Parses one .npy payload (format 1.0-3.0): magic, header dict, raw data.
core::Expected<NpyArray> parse_npy(const std::string& path, const std::string& name, const std::string& b) {
  const std::string where = "entry " + name + ": ";
  if (b.size() < 10 || b.compare(0, 6, "\x93NUMPY") != 0) return corrupt(path, where + "not an .npy array");
  const int major = static_cast<std::uint8_t>(b[6]);
  const std::size_t header_len = major == 1 ? u16(b, 8) : u32(b, 8);
  const std::size_t start = major == 1 ? 10 : 12;
  if (b.size() < start + header_len) return corrupt(path, where + "truncated header");
  const std::string header = b.substr(start, header_len);
  NpyArray out;
  out.name = name;
  const auto field = [&](const std::string& key) -> std::size_t {
    const std::size_t k = header.find("'" + key + "'");
    return k == std::string::npos ? k : header.find(':', k) + 1;
  };
  std::size_t k = field("descr");
  if (k == std::string::npos) return corrupt(path, where + "no descr");
  const std::size_t q0 = header.find('\'', k), q1 = header.find('\'', q0 + 1);
  out.dtype = header.substr(q0 + 1, q1 - q0 - 1);
  k = field("fortran_order");
  if (k == std::string::npos || header.find("True", k) == header.find_first_not_of(' ', k))
    return corrupt(path, where + "fortran_order arrays are not supported");
  k = field("shape");
  if (k == std::string::npos) return corrupt(path, where + "no shape");
  const std::size_t p0 = header.find('(', k), p1 = header.find(')', p0);
  std::size_t count = 1;
  for (std::size_t pos = p0 + 1; pos < p1;) {
    const std::size_t comma = header.find(',', pos);
    const std::string token = header.substr(pos, std::min(comma, p1) - pos);
    if (token.find_first_not_of(' ') != std::string::npos) {
      out.shape.push_back(std::stoll(token));
      count *= static_cast<std::size_t>(out.shape.back());
    }
    if (comma == std::string::npos || comma > p1) break;
    pos = comma + 1;
  }
  std::size_t item = 0;
  if (out.dtype == "<f4")
    item = 4;
  else if (out.dtype == "<f8" || out.dtype == "<i8")
    item = 8;
  else
    return core::make_error(core::ErrorCode::unsupported, where + "dtype " + out.dtype + " is not supported")
        .with_context("npz " + path);
  const std::size_t data = start + header_len;
  if (b.size() < data + count * item) return corrupt(path, where + "truncated data");
  out.values.resize(count);
  for (std::size_t e = 0; e < count; ++e) {
    const char* p = b.data() + data + e * item;
    if (out.dtype == "<f4") {
      float f;
      std::memcpy(&f, p, 4);
      out.values[e] = f;
    } else if (out.dtype == "<f8") {
      std::memcpy(&out.values[e], p, 8);
    } else {
      std::int64_t v;
      std::memcpy(&v, p, 8);
      out.values[e] = static_cast<double>(v);
    }
  }
  return out;
}

}  // namespace

core::Expected<std::vector<NpyArray>> read_npz(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::make_error(core::ErrorCode::not_found, "cannot open file").with_context("npz " + path);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The end-of-central-directory record (no archive comment in np.savez output, but search anyway).
  std::size_t eocd = std::string::npos;
  for (std::size_t at = b.size() >= 22 ? b.size() - 22 : std::string::npos; at != std::string::npos; --at) {
    if (u32(b, at) == 0x06054b50u) {
      eocd = at;
      break;
    }
    if (at == 0 || b.size() - at > 22 + 65535) break;
  }
  if (eocd == std::string::npos) return corrupt(path, "not a zip archive (no end of central directory)");
  const std::size_t entries = u16(b, eocd + 10);
  std::size_t at = u32(b, eocd + 16);
  std::vector<NpyArray> arrays;
  for (std::size_t e = 0; e < entries; ++e) {
    if (at + 46 > b.size() || u32(b, at) != 0x02014b50u) return corrupt(path, "bad central directory");
    const std::uint32_t method = u16(b, at + 10);
    const std::size_t size = u32(b, at + 20);
    const std::size_t name_len = u16(b, at + 28), extra_len = u16(b, at + 30), comment_len = u16(b, at + 32);
    const std::size_t local = u32(b, at + 42);
    if (at + 46 + name_len > b.size()) return corrupt(path, "bad central directory");
    std::string name = b.substr(at + 46, name_len);
    at += 46 + name_len + extra_len + comment_len;
    if (method != 0) return corrupt(path, "entry " + name + " is compressed (only np.savez archives are read)");
    if (local + 30 > b.size() || u32(b, local) != 0x04034b50u) return corrupt(path, "bad local header for " + name);
    const std::size_t data = local + 30 + u16(b, local + 26) + u16(b, local + 28);
    if (data + size > b.size()) return corrupt(path, "entry " + name + " is truncated");
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0) name.resize(name.size() - 4);
    auto array = parse_npy(path, name, b.substr(data, size));
    if (!array) return array.error();
    arrays.push_back(std::move(*array));
  }
  return arrays;
}

const NpyArray* find_array(const std::vector<NpyArray>& arrays, const std::string& name) {
  for (const NpyArray& a : arrays)
    if (a.name == name) return &a;
  return nullptr;
}

}  // namespace mimic::envs::reacher
