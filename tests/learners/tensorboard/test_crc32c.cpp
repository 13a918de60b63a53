#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>
import mimic.learners.tensorboard;

namespace {

namespace tb = mimic::learners::tensorboard;

std::uint32_t crc(std::string_view s) { return tb::crc32c(std::as_bytes(std::span(s.data(), s.size()))); }
std::uint32_t crc(const std::vector<unsigned char>& v) { return tb::crc32c(std::as_bytes(std::span(v))); }

TEST(Crc32c, MatchesTheCheckValueAndRfc3720Vectors) {
  EXPECT_EQ(crc("123456789"), 0xE3069283u);  // the CRC-32C check value
  EXPECT_EQ(crc(""), 0x00000000u);
  // RFC 3720 B.4: 32 bytes of zeros, of 0xFF, ascending 0..31 and descending 31..0.
  std::vector<unsigned char> zeros(32, 0), ones(32, 0xFF), up(32), down(32);
  for (int i = 0; i < 32; ++i) {
    up[static_cast<std::size_t>(i)] = static_cast<unsigned char>(i);
    down[static_cast<std::size_t>(i)] = static_cast<unsigned char>(31 - i);
  }
  EXPECT_EQ(crc(zeros), 0x8A9136AAu);
  EXPECT_EQ(crc(ones), 0x62A8AB43u);
  EXPECT_EQ(crc(up), 0x46DD794Eu);
  EXPECT_EQ(crc(down), 0x113FDB5Cu);
}

TEST(Crc32c, MaskRotatesAndAddsTheTfRecordConstant) {
  const std::string_view s = "123456789";
  const std::uint32_t c = 0xE3069283u;
  EXPECT_EQ(tb::masked_crc32c(std::as_bytes(std::span(s.data(), s.size()))), ((c >> 15) | (c << 17)) + 0xa282ead8u);
}

}  // namespace
