module;
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>
// Internal partition: little-endian byte encoding shared by the checkpoint, .npy and
// .safetensors code. Not exported; importers of mimic.checkpoint never see it.
module mimic.checkpoint:bytes;

namespace mimic::checkpoint::detail {

static_assert(std::endian::native == std::endian::little, "mimic's file formats assume a little-endian host");

/// Appends little-endian scalars and strings to a growing buffer.
class ByteWriter {
 public:
  void put_u8(std::uint8_t v) { bytes_.push_back(static_cast<std::byte>(v)); }
  void put_u16(std::uint16_t v) { put_raw(&v, 2); }
  void put_u32(std::uint32_t v) { put_raw(&v, 4); }
  void put_u64(std::uint64_t v) { put_raw(&v, 8); }
  void put_i64(std::int64_t v) { put_raw(&v, 8); }
  void put_f64(double v) { put_raw(&v, 8); }
  /// u32 length then the bytes.
  void put_string(std::string_view s) {
    put_u32(static_cast<std::uint32_t>(s.size()));
    put_raw(s.data(), s.size());
  }
  void put_bytes(std::span<const std::byte> b) { bytes_.insert(bytes_.end(), b.begin(), b.end()); }
  void put_raw(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  /// Overwrites 4 bytes at `offset` (for sizes and checksums known only later).
  void patch_u32(std::size_t offset, std::uint32_t v) { std::memcpy(bytes_.data() + offset, &v, 4); }
  /// Overwrites 8 bytes at `offset`.
  void patch_u64(std::size_t offset, std::uint64_t v) { std::memcpy(bytes_.data() + offset, &v, 8); }
  [[nodiscard]] std::size_t size() const { return bytes_.size(); }
  [[nodiscard]] std::vector<std::byte>& bytes() { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

/// Reads little-endian scalars from a bounded span. A read past the end sets a sticky failure
/// and returns zeros, so parsers check ok() once per record instead of after every field.
class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> bytes) : bytes_(bytes) {}
  std::uint8_t get_u8() {
    std::uint8_t v = 0;
    get_raw(&v, 1);
    return v;
  }
  std::uint16_t get_u16() {
    std::uint16_t v = 0;
    get_raw(&v, 2);
    return v;
  }
  std::uint32_t get_u32() {
    std::uint32_t v = 0;
    get_raw(&v, 4);
    return v;
  }
  std::uint64_t get_u64() {
    std::uint64_t v = 0;
    get_raw(&v, 8);
    return v;
  }
  std::int64_t get_i64() {
    std::int64_t v = 0;
    get_raw(&v, 8);
    return v;
  }
  double get_f64() {
    double v = 0;
    get_raw(&v, 8);
    return v;
  }
  /// u32 length then bytes; fails when the length exceeds `max_len` or the remaining bytes.
  std::string get_string(std::size_t max_len) {
    const std::uint32_t n = get_u32();
    if (!ok_ || n > max_len || n > remaining()) {
      ok_ = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  /// A view of the next `n` bytes (empty and failed when fewer remain).
  std::span<const std::byte> get_span(std::uint64_t n) {
    if (!ok_ || n > remaining()) {
      ok_ = false;
      return {};
    }
    auto s = bytes_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  void get_raw(void* out, std::size_t n) {
    if (!ok_ || n > remaining()) {
      ok_ = false;
      return;
    }
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
  }
  [[nodiscard]] std::size_t remaining() const { return bytes_.size() - pos_; }
  [[nodiscard]] std::size_t position() const { return pos_; }
  [[nodiscard]] bool ok() const { return ok_; }
  void fail() { ok_ = false; }

 private:
  std::span<const std::byte> bytes_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace mimic::checkpoint::detail
