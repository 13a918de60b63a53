module;
#include <cstdint>
#include <span>
#include <string_view>
export module mimic.core:hash;

export namespace mimic::core {

/// Streaming 64-bit FNV-1a hash, for determinism tests and content fingerprints (not security).
class Hasher {
 public:
  /// Feeds raw bytes.
  void update(std::span<const std::byte> bytes);
  /// Feeds the bytes of a float array (bitwise: -0.0 and 0.0 differ, as they should here).
  void update(std::span<const float> values);
  /// Feeds the bytes of a double array.
  void update(std::span<const double> values);
  /// Feeds a string.
  void update(std::string_view text);
  /// The hash of everything fed so far.
  [[nodiscard]] std::uint64_t digest() const { return state_; }

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ull;
};

/// Hash of one byte range.
std::uint64_t hash_bytes(std::span<const std::byte> bytes);

}  // namespace mimic::core
