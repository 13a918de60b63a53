// Every way a checkpoint file can be damaged must give one error line naming the path and the
// cause, never a crash or a huge allocation.

#include <string>
#include <vector>
#include "test_support.hpp"

using mimic::checkpoint::Checkpoint;
using mimic::core::ErrorCode;

namespace {

struct Fixture {
  std::string dir = test_support::scratch_dir();
  std::string good = dir + "/good.ckpt";
  std::vector<std::byte> bytes;
  Fixture() {
    EXPECT_TRUE(mimic::checkpoint::write_checkpoint(good, test_support::sample_checkpoint()));
    bytes = test_support::slurp(good);
  }
  // Writes `b` as a new file and returns the error line of reading it (fails the test if it loads).
  std::string load_error(const std::vector<std::byte>& b, const std::string& name, ErrorCode want) {
    const std::string path = dir + "/" + name;
    test_support::spit(path, b);
    auto r = mimic::checkpoint::read_checkpoint(path);
    EXPECT_FALSE(r) << name << " loaded";
    if (r) return {};
    EXPECT_EQ(r.error().code, want) << r.error().describe();
    const std::string line = r.error().describe();
    EXPECT_EQ(line.find('\n'), std::string::npos);
    EXPECT_EQ(line.rfind("checkpoint " + path + ": ", 0), 0u) << line;
    return line;
  }
  void refresh_section_crc(std::vector<std::byte>& b, std::size_t section_at) {
    // The section CRC covers its first 16 header bytes followed by the payload.
    const auto size = test_support::peek<std::uint64_t>(b, section_at + 8);
    std::vector<std::byte> covered(b.begin() + static_cast<std::ptrdiff_t>(section_at),
                                   b.begin() + static_cast<std::ptrdiff_t>(section_at + 16));
    covered.insert(covered.end(), b.begin() + static_cast<std::ptrdiff_t>(section_at + 24),
                   b.begin() + static_cast<std::ptrdiff_t>(section_at + 24 + size));
    test_support::poke(b, section_at + 16, test_support::crc32(covered.data(), covered.size()));
  }
  void refresh_header_crc(std::vector<std::byte>& b) { test_support::poke(b, 24, test_support::crc32(b.data(), 24)); }
};

// Offsets in the sample file: the parameters section starts right after the 32-byte header and
// its first tensor is "trunk.0.weight" (14 bytes) of rank 2.
constexpr std::size_t kSection = 32;
constexpr std::size_t kPayload = kSection + 24;
constexpr std::size_t kFirstDims = kPayload + 8 + 4 + 14 + 4;
constexpr std::size_t kFirstNbytes = kFirstDims + 16;

}  // namespace

TEST(CheckpointCorruption, MissingFileNamesPath) {
  Fixture f;
  const std::string path = f.dir + "/nope.ckpt";
  auto r = mimic::checkpoint::read_checkpoint(path);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_EQ(r.error().describe().rfind("checkpoint " + path + ": cannot open", 0), 0u) << r.error().describe();
}

TEST(CheckpointCorruption, TruncatedAtEveryKindOfBoundary) {
  Fixture f;
  ASSERT_EQ(test_support::peek<std::uint64_t>(f.bytes, kFirstNbytes), 6u * 11u * 4u);
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, std::size_t{31}, std::size_t{32}, std::size_t{40},
                          kFirstNbytes + 3, f.bytes.size() / 2, f.bytes.size() - 1}) {
    std::vector<std::byte> b(f.bytes.begin(), f.bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    const std::string line = f.load_error(b, "cut" + std::to_string(cut) + ".ckpt", ErrorCode::corrupt);
    EXPECT_NE(line.find("truncated"), std::string::npos) << line;
  }
}

TEST(CheckpointCorruption, FlippedDataByteFailsSectionChecksum) {
  Fixture f;
  auto b = f.bytes;
  b[kFirstNbytes + 8 + 17] ^= std::byte{0x01};  // one bit of a weight
  const std::string line = f.load_error(b, "flip.ckpt", ErrorCode::corrupt);
  EXPECT_NE(line.find("section 'parameters' checksum mismatch"), std::string::npos) << line;
}

TEST(CheckpointCorruption, FlippedHeaderByteFailsHeaderChecksum) {
  Fixture f;
  auto b = f.bytes;
  b[17] ^= std::byte{0x40};  // the declared file size
  const std::string line = f.load_error(b, "hdr.ckpt", ErrorCode::corrupt);
  EXPECT_NE(line.find("header checksum mismatch"), std::string::npos) << line;
}

TEST(CheckpointCorruption, EverySingleByteFlipIsDetected) {
  Fixture f;
  for (std::size_t i = 0; i < f.bytes.size(); ++i) {
    auto b = f.bytes;
    b[i] ^= std::byte{0x5a};
    auto r = mimic::checkpoint::decode_checkpoint(b);
    // Every byte, reserved words included, is covered by a checksum or a must-be-zero rule.
    ASSERT_FALSE(r) << "flip at byte " << i << " went unnoticed";
  }
}

TEST(CheckpointCorruption, WrongMagicIsNotACheckpoint) {
  Fixture f;
  const std::string text = "{\"this\": \"is json, not a checkpoint\"}";
  std::vector<std::byte> b(text.size());
  std::memcpy(b.data(), text.data(), text.size());
  const std::string line = f.load_error(b, "model.json", ErrorCode::corrupt);
  EXPECT_NE(line.find("not a mimic checkpoint (bad magic bytes)"), std::string::npos) << line;
}

TEST(CheckpointCorruption, NewerVersionIsRefusedByVersion) {
  Fixture f;
  auto b = f.bytes;
  test_support::poke<std::uint32_t>(b, 8, 2);
  f.refresh_header_crc(b);
  const std::string line = f.load_error(b, "v2.ckpt", ErrorCode::version);
  EXPECT_NE(line.find("unsupported format version 2 (this build reads version 1)"), std::string::npos) << line;
}

TEST(CheckpointCorruption, HugeTensorLengthDoesNotAllocate) {
  Fixture f;
  // Dimensions claiming 2^34 x 11 floats (~750 GB) with a consistent byte count and valid CRCs:
  // only the bounds check against the bytes really present can stop this.
  auto b = f.bytes;
  test_support::poke<std::int64_t>(b, kFirstDims, std::int64_t{1} << 34);
  test_support::poke<std::uint64_t>(b, kFirstNbytes, (std::uint64_t{1} << 34) * 11 * 4);
  f.refresh_section_crc(b, kSection);
  const std::string line = f.load_error(b, "huge.ckpt", ErrorCode::corrupt);
  EXPECT_NE(line.find("'trunk.0.weight' data is cut short"), std::string::npos) << line;

  auto c = f.bytes;  // a byte count that disagrees with the shape
  test_support::poke<std::uint64_t>(c, kFirstNbytes, std::uint64_t{100} << 30);
  f.refresh_section_crc(c, kSection);
  EXPECT_NE(f.load_error(c, "nbytes.ckpt", ErrorCode::corrupt).find("declares 107374182400 bytes for shape [6, 11]"),
            std::string::npos);

  auto d = f.bytes;  // a tensor count of 2^50
  test_support::poke<std::uint64_t>(d, kPayload, std::uint64_t{1} << 50);
  f.refresh_section_crc(d, kSection);
  EXPECT_NE(f.load_error(d, "count.ckpt", ErrorCode::corrupt).find("exceeds the section size"), std::string::npos);

  auto e = f.bytes;  // a section payload size beyond the file
  test_support::poke<std::uint64_t>(e, kSection + 8, std::uint64_t{100} << 30);
  EXPECT_NE(f.load_error(e, "section.ckpt", ErrorCode::corrupt).find("only"), std::string::npos);
}

TEST(CheckpointCorruption, TrailingGarbageIsReported) {
  Fixture f;
  auto b = f.bytes;
  b.push_back(std::byte{0});
  const std::string line = f.load_error(b, "trail.ckpt", ErrorCode::corrupt);
  EXPECT_NE(line.find("trailing data"), std::string::npos) << line;
}
