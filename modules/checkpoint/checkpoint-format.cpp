module;
#include <zlib.h>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
module mimic.checkpoint;

import mimic.core;
import :bytes;

// File layout (all little-endian; FORMAT.md has the full description):
//   header   32 bytes: "MIMICCKP", u32 version, u32 n_sections, u64 file size, u32 CRC32 of bytes 0..23, u32 0
//   section  24 bytes: u32 kind, u32 0, u64 payload size, u32 CRC32, u32 0; then the payload.
//            The CRC32 runs over the first 16 header bytes and then the payload, so a damaged kind
//            or size is caught too; reserved words must be zero.
// Every length read from the file is checked against the bytes that really remain before
// anything is allocated, so a corrupted length cannot ask for 100 GB.

namespace mimic::checkpoint {

namespace {

using detail::ByteReader;
using detail::ByteWriter;

constexpr char kMagic[8] = {'M', 'I', 'M', 'I', 'C', 'C', 'K', 'P'};
constexpr std::size_t kHeaderSize = 32;
constexpr std::size_t kSectionHeaderSize = 24;
constexpr std::size_t kMaxName = 4096;
constexpr std::uint8_t kMaxRank = 16;
constexpr std::uint32_t kMaxSections = 64;

enum SectionKind : std::uint32_t {
  kParameters = 1,
  kOptimizerTensors = 2,
  kOptimizerCounters = 3,
  kRngStates = 4,
  kNormalization = 5,
  kArchitecture = 6,
  kMetadata = 7,
};

std::string section_name(std::uint32_t kind) {
  switch (kind) {
    case kParameters:
      return "parameters";
    case kOptimizerTensors:
      return "optimizer tensors";
    case kOptimizerCounters:
      return "optimizer counters";
    case kRngStates:
      return "rng states";
    case kNormalization:
      return "normalization";
    case kArchitecture:
      return "architecture";
    case kMetadata:
      return "metadata";
    default:
      return "kind " + std::to_string(kind);
  }
}

std::uint32_t crc32_of(std::span<const std::byte> bytes) {
  return static_cast<std::uint32_t>(
      crc32_z(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<z_size_t>(bytes.size())));
}

std::uint32_t section_crc(std::span<const std::byte> head, std::span<const std::byte> payload) {
  const auto c = crc32_z(0L, reinterpret_cast<const Bytef*>(head.data()), static_cast<z_size_t>(head.size()));
  return static_cast<std::uint32_t>(
      crc32_z(c, reinterpret_cast<const Bytef*>(payload.data()), static_cast<z_size_t>(payload.size())));
}

core::Error corrupt(std::string what) { return core::make_error(core::ErrorCode::corrupt, std::move(what)); }

// --- encoding ---------------------------------------------------------------------------------

core::Expected<void> check_tensors(std::span<const NamedTensor> tensors, std::string_view section) {
  std::set<std::string_view> names;
  for (const auto& t : tensors) {
    if (t.name.empty() || t.name.size() > kMaxName)
      return core::make_error(core::ErrorCode::invalid_argument,
                              std::string(section) + ": tensor name must be 1.." + std::to_string(kMaxName) + " bytes");
    if (!names.insert(t.name).second)
      return core::make_error(core::ErrorCode::invalid_argument,
                              std::string(section) + ": duplicate tensor name '" + t.name + "'");
    if (t.shape.size() > kMaxRank)
      return core::make_error(core::ErrorCode::invalid_argument, "tensor '" + t.name + "' has rank > 16");
    for (auto d : t.shape)
      if (d < 0)
        return core::make_error(core::ErrorCode::invalid_argument, "tensor '" + t.name + "' has a negative dimension");
    if (t.data.size() != static_cast<std::size_t>(t.numel()) * dtype_size(t.dtype))
      return core::make_error(core::ErrorCode::invalid_argument,
                              "tensor '" + t.name + "': " + std::to_string(t.data.size()) + " data bytes for shape " +
                                  shape_string(t.shape) + " of " + std::string(dtype_name(t.dtype)));
    // NaN/Inf from a blown-up run must never be saved as if it were a model.
    if (t.dtype == DType::f32 || t.dtype == DType::f64) {
      const std::vector<double> values = t.to_f64();
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (!std::isfinite(values[i]))
          return core::make_error(core::ErrorCode::numeric, std::string("refusing to write ") + std::string(section) +
                                                                " tensor '" + t.name + "': non-finite value at index " +
                                                                std::to_string(i));
      }
    }
  }
  return {};
}

void put_tensors(ByteWriter& w, std::span<const NamedTensor> tensors) {
  w.put_u64(tensors.size());
  for (const auto& t : tensors) {
    w.put_string(t.name);
    w.put_u8(static_cast<std::uint8_t>(t.dtype));
    w.put_u8(static_cast<std::uint8_t>(t.shape.size()));
    w.put_u16(0);
    for (auto d : t.shape) w.put_i64(d);
    w.put_u64(t.data.size());
    w.put_bytes(t.data);
  }
}

void begin_section(ByteWriter& w, std::uint32_t kind, std::size_t& payload_start) {
  w.put_u32(kind);
  w.put_u32(0);
  w.put_u64(0);  // patched by end_section
  w.put_u32(0);  // patched by end_section
  w.put_u32(0);
  payload_start = w.size();
}

void end_section(ByteWriter& w, std::size_t payload_start) {
  const std::size_t size = w.size() - payload_start;
  w.patch_u64(payload_start - 16, size);
  w.patch_u32(payload_start - 8, section_crc(std::span(w.bytes()).subspan(payload_start - kSectionHeaderSize, 16),
                                             std::span(w.bytes()).subspan(payload_start, size)));
}

// --- decoding ---------------------------------------------------------------------------------

core::Expected<std::vector<NamedTensor>> get_tensors(ByteReader& r, const std::string& section) {
  const std::uint64_t count = r.get_u64();
  // Smallest record: name length, dtype, rank, padding and byte count.
  constexpr std::uint64_t kMinRecord = 4 + 1 + 1 + 2 + 8;
  if (!r.ok() || count > r.remaining() / kMinRecord)
    return corrupt(section + ": tensor count " + std::to_string(count) + " exceeds the section size");
  std::vector<NamedTensor> out;
  out.reserve(static_cast<std::size_t>(count));
  std::set<std::string> names;
  for (std::uint64_t i = 0; i < count; ++i) {
    NamedTensor t;
    t.name = r.get_string(kMaxName);
    const std::uint8_t code = r.get_u8();
    const std::uint8_t rank = r.get_u8();
    (void)r.get_u16();
    if (!r.ok()) return corrupt(section + ": tensor record " + std::to_string(i) + " is cut short");
    if (!is_valid_dtype_code(code))
      return corrupt(section + ": tensor '" + t.name + "' has invalid dtype code " + std::to_string(code));
    if (rank > kMaxRank) return corrupt(section + ": tensor '" + t.name + "' has rank " + std::to_string(rank));
    t.dtype = static_cast<DType>(code);
    std::uint64_t numel = 1;
    bool overflow = false;
    for (std::uint8_t k = 0; k < rank; ++k) {
      const std::int64_t d = r.get_i64();
      if (d < 0) return corrupt(section + ": tensor '" + t.name + "' has a negative dimension");
      const auto ud = static_cast<std::uint64_t>(d);
      if (ud != 0 && numel > std::numeric_limits<std::uint64_t>::max() / 8 / ud) overflow = true;
      numel *= ud;
      t.shape.push_back(d);
    }
    const std::uint64_t nbytes = r.get_u64();
    if (!r.ok()) return corrupt(section + ": tensor '" + t.name + "' header is cut short");
    if (overflow || nbytes != numel * dtype_size(t.dtype))
      return corrupt(section + ": tensor '" + t.name + "' declares " + std::to_string(nbytes) + " bytes for shape " +
                     shape_string(t.shape));
    const auto payload = r.get_span(nbytes);
    if (!r.ok()) return corrupt(section + ": tensor '" + t.name + "' data is cut short");
    t.data.assign(payload.begin(), payload.end());
    if (!names.insert(t.name).second) return corrupt(section + ": duplicate tensor name '" + t.name + "'");
    out.push_back(std::move(t));
  }
  return out;
}

core::Expected<void> decode_section(std::uint32_t kind, std::span<const std::byte> payload, Checkpoint& out) {
  ByteReader r(payload);
  const std::string name = section_name(kind);
  switch (kind) {
    case kParameters:
    case kOptimizerTensors:
    case kNormalization: {
      auto tensors = get_tensors(r, name);
      if (!tensors) return tensors.error();
      auto& dst = kind == kParameters         ? out.parameters
                  : kind == kOptimizerTensors ? out.optimizer.tensors
                                              : out.normalization;
      dst = std::move(*tensors);
      break;
    }
    case kOptimizerCounters:
    case kMetadata: {
      const std::uint64_t count = r.get_u64();
      if (!r.ok() || count > r.remaining() / 8) return corrupt(name + ": entry count exceeds the section size");
      for (std::uint64_t i = 0; i < count; ++i) {
        std::string key = r.get_string(kMaxName);
        if (kind == kOptimizerCounters) {
          const std::int64_t v = r.get_i64();
          if (!r.ok()) break;
          if (!out.optimizer.counters.emplace(std::move(key), v).second) return corrupt(name + ": duplicate key");
        } else {
          std::string v = r.get_string(payload.size());
          if (!r.ok()) break;
          if (!out.metadata.emplace(std::move(key), std::move(v)).second) return corrupt(name + ": duplicate key");
        }
      }
      if (!r.ok()) return corrupt(name + ": entries are cut short");
      break;
    }
    case kRngStates: {
      const std::uint64_t count = r.get_u64();
      constexpr std::uint64_t kRecord = 4 + 3 * 8 + 6 * 4 + 8;
      if (!r.ok() || count > r.remaining() / kRecord) return corrupt(name + ": entry count exceeds the section size");
      for (std::uint64_t i = 0; i < count; ++i) {
        std::string key = r.get_string(kMaxName);
        core::RngState s;
        s.seed = r.get_u64();
        s.stream = r.get_u64();
        s.counter = r.get_u64();
        for (auto& b : s.block) b = r.get_u32();
        s.used = r.get_u32();
        s.has_spare = r.get_u32();
        s.spare = r.get_f64();
        if (!r.ok()) return corrupt(name + ": entries are cut short");
        if (s.used > 4 || s.has_spare > 1) return corrupt(name + ": state '" + key + "' is invalid");
        if (!out.rng_states.emplace(std::move(key), s).second) return corrupt(name + ": duplicate key");
      }
      break;
    }
    case kArchitecture:
      out.architecture.assign(reinterpret_cast<const char*>(payload.data()), payload.size());
      return {};
    default:
      return {};  // sections added by later minor revisions are skipped, not misread
  }
  if (r.remaining() != 0) return corrupt(name + ": " + std::to_string(r.remaining()) + " unexpected trailing bytes");
  return {};
}

}  // namespace

core::Expected<std::vector<std::byte>> encode_checkpoint(const Checkpoint& ckpt) {
  for (auto [tensors, section] : {std::pair{std::span<const NamedTensor>(ckpt.parameters), "parameter"},
                                  std::pair{std::span<const NamedTensor>(ckpt.optimizer.tensors), "optimizer"},
                                  std::pair{std::span<const NamedTensor>(ckpt.normalization), "normalization"}}) {
    auto ok = check_tensors(tensors, section);
    if (!ok) return ok.error();
  }
  ByteWriter w;
  w.put_raw(kMagic, 8);
  w.put_u32(kFormatVersion);
  w.put_u32(7);
  w.put_u64(0);  // file size, patched below
  w.put_u32(0);  // header CRC, patched below
  w.put_u32(0);
  std::size_t start = 0;
  begin_section(w, kParameters, start);
  put_tensors(w, ckpt.parameters);
  end_section(w, start);
  begin_section(w, kOptimizerTensors, start);
  put_tensors(w, ckpt.optimizer.tensors);
  end_section(w, start);
  begin_section(w, kOptimizerCounters, start);
  w.put_u64(ckpt.optimizer.counters.size());
  for (const auto& [k, v] : ckpt.optimizer.counters) {
    w.put_string(k);
    w.put_i64(v);
  }
  end_section(w, start);
  begin_section(w, kRngStates, start);
  w.put_u64(ckpt.rng_states.size());
  for (const auto& [k, s] : ckpt.rng_states) {
    w.put_string(k);
    w.put_u64(s.seed);
    w.put_u64(s.stream);
    w.put_u64(s.counter);
    for (auto b : s.block) w.put_u32(b);
    w.put_u32(s.used);
    w.put_u32(s.has_spare);
    w.put_f64(s.spare);
  }
  end_section(w, start);
  begin_section(w, kNormalization, start);
  put_tensors(w, ckpt.normalization);
  end_section(w, start);
  begin_section(w, kArchitecture, start);
  w.put_raw(ckpt.architecture.data(), ckpt.architecture.size());
  end_section(w, start);
  begin_section(w, kMetadata, start);
  w.put_u64(ckpt.metadata.size());
  for (const auto& [k, v] : ckpt.metadata) {
    if (k.size() > kMaxName)
      return core::make_error(core::ErrorCode::invalid_argument, "metadata key longer than 4096 bytes");
    w.put_string(k);
    w.put_string(v);
  }
  end_section(w, start);
  for (const auto& [k, v] : ckpt.optimizer.counters)
    if (k.size() > kMaxName) return core::make_error(core::ErrorCode::invalid_argument, "counter name too long");
  for (const auto& [k, v] : ckpt.rng_states)
    if (k.size() > kMaxName) return core::make_error(core::ErrorCode::invalid_argument, "rng state name too long");
  w.patch_u64(16, w.size());
  w.patch_u32(24, crc32_of(std::span(w.bytes()).first(24)));
  return std::move(w.bytes());
}

core::Expected<Checkpoint> decode_checkpoint(std::span<const std::byte> bytes) {
  if (bytes.size() == 0) return corrupt("empty file (truncated)");
  if (std::memcmp(bytes.data(), kMagic, std::min<std::size_t>(8, bytes.size())) != 0)
    return corrupt("not a mimic checkpoint (bad magic bytes)");
  if (bytes.size() < kHeaderSize)
    return corrupt("truncated: file has " + std::to_string(bytes.size()) + " bytes, the header alone has 32");
  ByteReader r(bytes);
  (void)r.get_span(8);
  const std::uint32_t version = r.get_u32();
  const std::uint32_t n_sections = r.get_u32();
  const std::uint64_t declared_size = r.get_u64();
  const std::uint32_t header_crc = r.get_u32();
  const std::uint32_t header_reserved = r.get_u32();
  if (header_crc != crc32_of(bytes.first(24)) || header_reserved != 0)
    return corrupt("header checksum mismatch (file corrupted)");
  if (version != kFormatVersion)
    return core::make_error(core::ErrorCode::version, "unsupported format version " + std::to_string(version) +
                                                          " (this build reads version " +
                                                          std::to_string(kFormatVersion) + ")");
  if (declared_size > bytes.size())
    return corrupt("truncated: file has " + std::to_string(bytes.size()) + " bytes, header declares " +
                   std::to_string(declared_size));
  if (declared_size < bytes.size())
    return corrupt("file has " + std::to_string(bytes.size()) + " bytes, header declares " +
                   std::to_string(declared_size) + " (trailing data)");
  if (n_sections > kMaxSections) return corrupt("implausible section count " + std::to_string(n_sections));
  Checkpoint out;
  std::set<std::uint32_t> seen;
  for (std::uint32_t i = 0; i < n_sections; ++i) {
    if (r.remaining() < kSectionHeaderSize)
      return corrupt("truncated: section " + std::to_string(i) + " header is cut short");
    const auto head = bytes.subspan(r.position(), 16);
    const std::uint32_t kind = r.get_u32();
    const std::uint32_t reserved0 = r.get_u32();
    const std::uint64_t size = r.get_u64();
    const std::uint32_t crc = r.get_u32();
    const std::uint32_t reserved1 = r.get_u32();
    const std::string name = section_name(kind);
    if (size > r.remaining())
      return corrupt("section '" + name + "' declares " + std::to_string(size) + " bytes, only " +
                     std::to_string(r.remaining()) + " remain");
    const auto payload = r.get_span(size);
    if (crc != section_crc(head, payload) || reserved0 != 0 || reserved1 != 0)
      return corrupt("section '" + name + "' checksum mismatch (file corrupted)");
    if (!seen.insert(kind).second) return corrupt("section '" + name + "' appears twice");
    auto ok = decode_section(kind, payload, out);
    if (!ok) return ok.error();
  }
  if (r.remaining() != 0) return corrupt(std::to_string(r.remaining()) + " bytes after the last section");
  return out;
}

}  // namespace mimic::checkpoint
