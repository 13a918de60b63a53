module;
#include <cstddef>
#include <span>
#include <string>
#include <vector>
export module mimic.checkpoint:file;

import mimic.core;

export namespace mimic::checkpoint {

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, fsync, rename
/// over `path`, fsync of the directory. Readers see the old file or the complete new one, never
/// a half-written file; on failure the temporary is removed and `path` is untouched.
core::Expected<void> write_file_atomic(const std::string& path, std::span<const std::byte> bytes);

/// A fresh, unused sibling name for `path` ("<path>.tmp-<pid>-<n>") for writers that need a
/// real file to write into (HDF5); finish with commit_temp_file or discard_temp_file.
std::string temp_path_for(const std::string& path);

/// fsyncs `temp`, renames it over `path` and fsyncs the directory; removes `temp` on failure.
core::Expected<void> commit_temp_file(const std::string& temp, const std::string& path);

/// Removes a temporary file left by a failed writer (ignores a missing file).
void discard_temp_file(const std::string& temp);

/// Reads a whole file. Errors name no path (callers add it as context): "cannot open: <errno text>".
core::Expected<std::vector<std::byte>> read_file_bytes(const std::string& path);

}  // namespace mimic::checkpoint
