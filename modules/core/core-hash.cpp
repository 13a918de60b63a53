module;
#include <cstdint>
#include <span>
#include <string_view>
module mimic.core;

namespace mimic::core {

void Hasher::update(std::span<const std::byte> bytes) {
  std::uint64_t h = state_;
  for (std::byte b : bytes) {
    h ^= static_cast<std::uint64_t>(b);
    h *= 0x100000001b3ull;
  }
  state_ = h;
}

void Hasher::update(std::span<const float> values) { update(std::as_bytes(values)); }

void Hasher::update(std::span<const double> values) { update(std::as_bytes(values)); }

void Hasher::update(std::string_view text) { update(std::as_bytes(std::span<const char>(text.data(), text.size()))); }

std::uint64_t hash_bytes(std::span<const std::byte> bytes) {
  Hasher hasher;
  hasher.update(bytes);
  return hasher.digest();
}

}  // namespace mimic::core
