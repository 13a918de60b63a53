module;
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <utility>
#include <vector>
module mimic.checkpoint;

import mimic.core;
import :bytes;

namespace mimic::checkpoint {

namespace {

using Json = nlohmann::json;

constexpr std::uint64_t kMaxHeader = 100'000'000;  // the reference implementation's limit

const char* st_dtype(DType dtype) {
  switch (dtype) {
    case DType::f32:
      return "F32";
    case DType::f64:
      return "F64";
    case DType::i64:
      return "I64";
    case DType::u8:
      return "U8";
  }
  return "";
}

core::Error bad(std::string what) { return core::make_error(core::ErrorCode::corrupt, std::move(what)); }

}  // namespace

core::Expected<void> write_safetensors(const std::string& path, std::span<const NamedTensor> tensors,
                                       const std::map<std::string, std::string>& metadata) {
  Json header = Json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::uint64_t offset = 0;
  for (const auto& t : tensors) {
    if (t.name.empty() || t.name == "__metadata__" || header.contains(t.name))
      return core::make_error(core::ErrorCode::invalid_argument,
                              "empty, reserved or duplicate tensor name '" + t.name + "'")
          .with_context(path);
    header[t.name] = {
        {"dtype", st_dtype(t.dtype)}, {"shape", t.shape}, {"data_offsets", {offset, offset + t.data.size()}}};
    offset += t.data.size();
  }
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // data starts 8-byte aligned
  detail::ByteWriter w;
  w.put_u64(text.size());
  w.put_raw(text.data(), text.size());
  for (const auto& t : tensors) w.put_bytes(t.data);
  auto ok = write_file_atomic(path, w.bytes());
  if (!ok) return ok.error().with_context(path);
  return {};
}

core::Expected<std::vector<NamedTensor>> read_safetensors(const std::string& path,
                                                          std::map<std::string, std::string>* metadata) {
  auto file = read_file_bytes(path);
  if (!file) return file.error().with_context(path);
  const std::span<const std::byte> bytes = *file;
  detail::ByteReader r(bytes);
  const std::uint64_t header_len = r.get_u64();
  if (!r.ok()) return bad("truncated: no header length").with_context(path);
  if (header_len > kMaxHeader || header_len > r.remaining())
    return bad("header length " + std::to_string(header_len) + " exceeds the file").with_context(path);
  const auto text = r.get_span(header_len);
  const Json header = Json::parse(reinterpret_cast<const char*>(text.data()),
                                  reinterpret_cast<const char*>(text.data()) + text.size(), nullptr, false);
  if (header.is_discarded() || !header.is_object()) return bad("header is not a JSON object").with_context(path);
  const auto buffer = bytes.subspan(r.position());
  std::vector<std::pair<std::uint64_t, NamedTensor>> found;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (metadata != nullptr && entry.is_object())
        for (const auto& [k, v] : entry.items())
          if (v.is_string()) (*metadata)[k] = v.get<std::string>();
      continue;
    }
    if (!entry.is_object() || !entry.contains("dtype") || !entry.contains("shape") || !entry.contains("data_offsets") ||
        !entry["dtype"].is_string() || !entry["shape"].is_array() || !entry["data_offsets"].is_array() ||
        entry["data_offsets"].size() != 2)
      return bad("entry '" + name + "' lacks dtype, shape or data_offsets").with_context(path);
    NamedTensor t;
    t.name = name;
    const std::string dt = entry["dtype"].get<std::string>();
    if (dt == "F32")
      t.dtype = DType::f32;
    else if (dt == "F64")
      t.dtype = DType::f64;
    else if (dt == "I64")
      t.dtype = DType::i64;
    else if (dt == "U8" || dt == "BOOL")
      t.dtype = DType::u8;
    else
      return core::make_error(core::ErrorCode::unsupported, "entry '" + name + "': dtype " + dt + " is not supported")
          .with_context(path);
    std::uint64_t numel = 1;
    for (const auto& d : entry["shape"]) {
      if (!d.is_number_unsigned()) return bad("entry '" + name + "': bad shape").with_context(path);
      const auto v = d.get<std::uint64_t>();
      if (v != 0 && numel > buffer.size() / v + 1)
        return bad("entry '" + name + "': shape exceeds the file").with_context(path);
      numel *= v;
      t.shape.push_back(static_cast<std::int64_t>(v));
    }
    const auto& offs = entry["data_offsets"];
    if (!offs[0].is_number_unsigned() || !offs[1].is_number_unsigned())
      return bad("entry '" + name + "': bad data_offsets").with_context(path);
    const auto begin = offs[0].get<std::uint64_t>(), end = offs[1].get<std::uint64_t>();
    if (begin > end || end > buffer.size() || end - begin != numel * dtype_size(t.dtype))
      return bad("entry '" + name + "': data_offsets [" + std::to_string(begin) + ", " + std::to_string(end) +
                 ") do not fit shape " + shape_string(t.shape) + " in a " + std::to_string(buffer.size()) +
                 "-byte buffer")
          .with_context(path);
    const auto data = buffer.subspan(begin, end - begin);
    t.data.assign(data.begin(), data.end());
    ranges.emplace_back(begin, end);
    found.emplace_back(begin, std::move(t));
  }
  // The format requires the tensors to tile the buffer exactly: no holes, no overlaps.
  std::sort(ranges.begin(), ranges.end());
  std::uint64_t expect = 0;
  for (const auto& [b, e] : ranges) {
    if (b != expect)
      return bad("tensor data overlaps or leaves a hole at byte " + std::to_string(expect)).with_context(path);
    expect = e;
  }
  if (expect != buffer.size())
    return bad("data buffer has " + std::to_string(buffer.size() - expect) + " unindexed bytes").with_context(path);
  // File order = data order; zero-size tensors sharing an offset keep header order.
  std::vector<std::size_t> order(found.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return found[a].first != found[b].first ? found[a].first < found[b].first : a < b;
  });
  std::vector<NamedTensor> out;
  for (std::size_t i : order) out.push_back(std::move(found[i].second));
  return out;
}

}  // namespace mimic::checkpoint
