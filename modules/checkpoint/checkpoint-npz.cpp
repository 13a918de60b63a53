module;
#include <zip.h>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <set>
#include <span>
#include <string>
#include <vector>
module mimic.checkpoint;

import mimic.core;

namespace mimic::checkpoint {

namespace {

// A fixed member time keeps exported archives byte-identical between runs.
constexpr time_t kMemberTime = 946684800;  // 2000-01-01

std::string zip_message(zip_error_t* error) { return zip_error_strerror(error); }

core::Error zip_failure(zip_t* archive, const std::string& what) {
  return core::make_error(core::ErrorCode::io, what + ": " + zip_message(zip_get_error(archive)));
}

// Builds the archive in a libzip memory source, so the bytes can go through the same atomic
// writer as checkpoints instead of libzip's own rename.
core::Expected<std::vector<std::byte>> build_zip(std::span<const NamedTensor> tensors,
                                                 std::vector<std::vector<std::byte>>& members) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* memory = zip_source_buffer_create(nullptr, 0, 0, &error);
  if (memory == nullptr) return core::make_error(core::ErrorCode::io, "zip: " + zip_message(&error));
  zip_source_keep(memory);
  zip_t* archive = zip_open_from_source(memory, ZIP_TRUNCATE, &error);
  if (archive == nullptr) {
    zip_source_free(memory);
    return core::make_error(core::ErrorCode::io, "zip: " + zip_message(&error));
  }
  for (std::size_t i = 0; i < tensors.size(); ++i) {
    const auto& bytes = members[i];
    zip_source_t* src = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    const std::string member = tensors[i].name + ".npy";
    const zip_int64_t index =
        src == nullptr ? -1 : zip_file_add(archive, member.c_str(), src, ZIP_FL_ENC_UTF_8 | ZIP_FL_OVERWRITE);
    if (index < 0) {
      if (src != nullptr) zip_source_free(src);
      auto e = zip_failure(archive, "cannot add " + member);
      zip_discard(archive);
      zip_source_free(memory);
      return e;
    }
    zip_set_file_compression(archive, static_cast<zip_uint64_t>(index), ZIP_CM_STORE, 0);
    zip_file_set_mtime(archive, static_cast<zip_uint64_t>(index), kMemberTime, 0);
  }
  if (zip_close(archive) != 0) {
    auto e = zip_failure(archive, "cannot finish the archive");
    zip_discard(archive);
    zip_source_free(memory);
    return e;
  }
  std::vector<std::byte> out;
  if (zip_source_open(memory) != 0) {
    zip_source_free(memory);
    return core::make_error(core::ErrorCode::io, "zip: cannot reopen the memory archive");
  }
  zip_source_seek(memory, 0, SEEK_END);
  const zip_int64_t size = zip_source_tell(memory);
  zip_source_seek(memory, 0, SEEK_SET);
  out.resize(static_cast<std::size_t>(size < 0 ? 0 : size));
  const zip_int64_t got = zip_source_read(memory, out.data(), out.size());
  zip_source_close(memory);
  zip_source_free(memory);
  if (got != size) return core::make_error(core::ErrorCode::io, "zip: short read of the memory archive");
  return out;
}

}  // namespace

core::Expected<void> write_npz(const std::string& path, std::span<const NamedTensor> tensors) {
  std::set<std::string> names;
  std::vector<std::vector<std::byte>> members;
  for (const auto& t : tensors) {
    if (t.name.empty() || !names.insert(t.name).second)
      return core::make_error(core::ErrorCode::invalid_argument, "empty or duplicate array name '" + t.name + "'")
          .with_context(path);
    members.push_back(encode_npy(t));
  }
  auto bytes = build_zip(tensors, members);
  if (!bytes) return bytes.error().with_context(path);
  auto ok = write_file_atomic(path, *bytes);
  if (!ok) return ok.error().with_context(path);
  return {};
}

core::Expected<std::vector<NamedTensor>> read_npz(const std::string& path) {
  auto on_disk = read_file_bytes(path);  // for the error code of a missing file and the size bound
  if (!on_disk) return on_disk.error().with_context(path);
  const std::uint64_t file_size = on_disk->size();
  on_disk->clear();
  on_disk->shrink_to_fit();
  int code = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code);
  if (archive == nullptr) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    auto e = core::make_error(core::ErrorCode::corrupt, "not a readable .npz archive (" + zip_message(&error) + ")");
    zip_error_fini(&error);
    return e.with_context(path);
  }
  std::vector<NamedTensor> out;
  const zip_int64_t n = zip_get_num_entries(archive, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(archive, static_cast<zip_uint64_t>(i), 0, &st) != 0) {
      auto e = zip_failure(archive, "cannot stat member " + std::to_string(i));
      zip_discard(archive);
      return e.with_context(path);
    }
    std::string member = st.name != nullptr ? st.name : "";
    if (member.size() < 4 || member.substr(member.size() - 4) != ".npy") continue;
    // Deflate cannot expand more than ~1032:1, so a declared size beyond that (or a stored
    // member larger than the file) is a corrupt header, not a reason to allocate.
    const bool stored = st.comp_method == ZIP_CM_STORE;
    const std::uint64_t bound = stored ? file_size : st.comp_size * 1100 + 4096;
    if (st.size > bound || st.comp_size > file_size) {
      zip_discard(archive);
      return core::make_error(core::ErrorCode::corrupt, "member " + member + " declares " + std::to_string(st.size) +
                                                            " bytes, impossible for this archive")
          .with_context(path);
    }
    zip_file_t* file = zip_fopen_index(archive, static_cast<zip_uint64_t>(i), 0);
    if (file == nullptr) {
      auto e = zip_failure(archive, "cannot open member " + member);
      zip_discard(archive);
      return e.with_context(path);
    }
    std::vector<std::byte> bytes(static_cast<std::size_t>(st.size));
    const zip_int64_t got = zip_fread(file, bytes.data(), bytes.size());
    char probe = 0;
    // One more read reaches end-of-member, where libzip verifies the CRC.
    const zip_int64_t extra = got == static_cast<zip_int64_t>(bytes.size()) ? zip_fread(file, &probe, 1) : -1;
    std::string why = got < 0 || extra < 0 ? zip_message(zip_file_get_error(file)) : "";
    zip_fclose(file);
    if (got != static_cast<zip_int64_t>(bytes.size()) || extra != 0) {
      zip_discard(archive);
      return core::make_error(core::ErrorCode::corrupt,
                              "member " + member + " is damaged" + (why.empty() ? std::string() : " (" + why + ")"))
          .with_context(path);
    }
    auto tensor = decode_npy(bytes, member.substr(0, member.size() - 4));
    if (!tensor) {
      zip_discard(archive);
      return tensor.error().with_context(path);
    }
    out.push_back(std::move(*tensor));
  }
  zip_discard(archive);
  return out;
}

}  // namespace mimic::checkpoint
