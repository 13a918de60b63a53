module;
#include <cstddef>
#include <cstdint>
#include <span>
export module mimic.learners.tensorboard:crc32c;

export namespace mimic::learners::tensorboard {

/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78, RFC 3720) of `bytes`; crc32c("123456789") = 0xE3069283.
std::uint32_t crc32c(std::span<const std::byte> bytes);

/// TFRecord's masked CRC: ((crc >> 15) | (crc << 17)) + 0xa282ead8, so a CRC stored inside data
/// that is itself checksummed does not check out by accident.
std::uint32_t masked_crc32c(std::span<const std::byte> bytes);

}  // namespace mimic::learners::tensorboard
