module;
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.checkpoint;

import mimic.core;
import :bytes;

namespace mimic::checkpoint {

namespace {

core::Error bad(std::string what) { return core::make_error(core::ErrorCode::corrupt, std::move(what)); }

std::string_view npy_descr(DType dtype) {
  switch (dtype) {
    case DType::f32:
      return "<f4";
    case DType::f64:
      return "<f8";
    case DType::i64:
      return "<i8";
    case DType::u8:
      return "|u1";
  }
  return "";
}

// The .npy header is a Python dict literal. Only the three keys NumPy writes are understood and
// only literal strings, booleans and integer tuples are accepted: nothing is evaluated.
struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<std::int64_t> shape;
  bool has_descr = false, has_order = false, has_shape = false;
};

class HeaderParser {
 public:
  explicit HeaderParser(std::string_view text) : s_(text) {}

  core::Expected<NpyHeader> parse() {
    NpyHeader h;
    skip();
    if (!eat('{')) return bad("npy header is not a dict");
    while (true) {
      skip();
      if (eat('}')) break;
      std::string key;
      if (!string_literal(key)) return bad("npy header: expected a quoted key");
      skip();
      if (!eat(':')) return bad("npy header: expected ':' after '" + key + "'");
      skip();
      if (key == "descr") {
        if (!string_literal(h.descr)) return bad("npy header: descr is not a string");
        h.has_descr = true;
      } else if (key == "fortran_order") {
        if (s_.substr(pos_, 4) == "True") {
          h.fortran_order = true;
          pos_ += 4;
        } else if (s_.substr(pos_, 5) == "False") {
          h.fortran_order = false;
          pos_ += 5;
        } else
          return bad("npy header: fortran_order is not True/False");
        h.has_order = true;
      } else if (key == "shape") {
        if (!shape_tuple(h.shape)) return bad("npy header: shape is not a tuple of integers");
        h.has_shape = true;
      } else {
        return bad("npy header: unknown key '" + key + "'");
      }
      skip();
      if (eat(',')) continue;
      skip();
      if (eat('}')) break;
      return bad("npy header: expected ',' or '}'");
    }
    if (!h.has_descr || !h.has_order || !h.has_shape) return bad("npy header lacks descr, fortran_order or shape");
    return h;
  }

 private:
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool eat(char c) {
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool string_literal(std::string& out) {
    if (pos_ >= s_.size() || (s_[pos_] != '\'' && s_[pos_] != '"')) return false;
    const char q = s_[pos_++];
    const auto end = s_.find(q, pos_);
    if (end == std::string_view::npos) return false;
    out = std::string(s_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return true;
  }
  bool shape_tuple(std::vector<std::int64_t>& out) {
    if (!eat('(')) return false;
    while (true) {
      skip();
      if (eat(')')) return true;
      std::int64_t v = 0;
      std::size_t digits = 0;
      while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
        if (v > (std::numeric_limits<std::int64_t>::max() - 9) / 10) return false;
        v = v * 10 + (s_[pos_++] - '0');
        ++digits;
      }
      if (pos_ < s_.size() && s_[pos_] == 'L') ++pos_;  // Python 2 longs
      if (digits == 0 || out.size() >= 32) return false;
      out.push_back(v);
      skip();
      if (eat(')')) return true;
      if (!eat(',')) return false;
    }
  }
  std::string_view s_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<std::byte> encode_npy(const NamedTensor& tensor) {
  std::string header = "{'descr': '" + std::string(npy_descr(tensor.dtype)) + "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < tensor.shape.size(); ++i) {
    header += std::to_string(tensor.shape[i]);
    if (i + 1 < tensor.shape.size() || tensor.shape.size() == 1) header += ",";
    if (i + 1 < tensor.shape.size()) header += " ";
  }
  header += "), }";
  // NumPy pads with spaces and a final newline so the data starts on a 64-byte boundary.
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  detail::ByteWriter w;
  w.put_raw("\x93NUMPY", 6);
  w.put_u8(1);
  w.put_u8(0);
  w.put_u16(static_cast<std::uint16_t>(header.size()));
  w.put_raw(header.data(), header.size());
  w.put_bytes(tensor.data);
  return std::move(w.bytes());
}

core::Expected<NamedTensor> decode_npy(std::span<const std::byte> bytes, std::string name) {
  detail::ByteReader r(bytes);
  const auto magic = r.get_span(6);
  if (!r.ok() || std::memcmp(magic.data(), "\x93NUMPY", 6) != 0)
    return bad("'" + name + "' is not a .npy array (bad magic)");
  const std::uint8_t major = r.get_u8();
  (void)r.get_u8();
  std::uint32_t header_len = 0;
  if (major == 1)
    header_len = r.get_u16();
  else if (major == 2 || major == 3)
    header_len = r.get_u32();
  else
    return core::make_error(core::ErrorCode::version,
                            "'" + name + "': npy format version " + std::to_string(major) + " is not supported");
  const auto text = r.get_span(header_len);
  if (!r.ok()) return bad("'" + name + "': npy header is cut short");
  auto header = HeaderParser(std::string_view(reinterpret_cast<const char*>(text.data()), text.size())).parse();
  if (!header) return header.error().with_context("'" + name + "'");
  if (header->fortran_order)
    return core::make_error(core::ErrorCode::unsupported, "'" + name + "': Fortran-order arrays are not supported");
  const std::string& d = header->descr;
  DType dtype = DType::f32;
  std::size_t item = 0;
  if (d == "<f4") {
    dtype = DType::f32;
    item = 4;
  } else if (d == "<f8") {
    dtype = DType::f64;
    item = 8;
  } else if (d == "<i8") {
    dtype = DType::i64;
    item = 8;
  } else if (d == "<i4") {
    dtype = DType::i64;
    item = 4;
  } else if (d == "|u1" || d == "<u1" || d == "|b1") {
    dtype = DType::u8;
    item = 1;
  } else
    return core::make_error(core::ErrorCode::unsupported,
                            "'" + name + "': dtype '" + d + "' is not supported (want <f4, <f8, <i8, <i4, |u1 or |b1)");
  std::uint64_t numel = 1;
  for (auto dim : header->shape) {
    if (dim != 0 && numel > std::numeric_limits<std::uint64_t>::max() / 8 / static_cast<std::uint64_t>(dim))
      return bad("'" + name + "': shape " + shape_string(header->shape) + " overflows");
    numel *= static_cast<std::uint64_t>(dim);
  }
  if (numel * item != r.remaining())
    return bad("'" + name + "': shape " + shape_string(header->shape) + " of " + d + " needs " +
               std::to_string(numel * item) + " bytes, the file holds " + std::to_string(r.remaining()));
  const auto payload = r.get_span(r.remaining());
  NamedTensor t;
  t.name = std::move(name);
  t.dtype = dtype;
  t.shape = header->shape;
  if (d == "<i4") {
    t.data.resize(numel * 8);
    for (std::uint64_t i = 0; i < numel; ++i) {
      std::int32_t v = 0;
      std::memcpy(&v, payload.data() + i * 4, 4);
      const std::int64_t w = v;
      std::memcpy(t.data.data() + i * 8, &w, 8);
    }
  } else {
    t.data.assign(payload.begin(), payload.end());
  }
  if (d == "|b1")
    for (auto& b : t.data) b = static_cast<std::byte>(b != std::byte{0});
  return t;
}

}  // namespace mimic::checkpoint
