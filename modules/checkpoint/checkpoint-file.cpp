module;
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <span>
#include <string>
#include <vector>
module mimic.checkpoint;

import mimic.core;

namespace mimic::checkpoint {

namespace {

core::Error io_error(const std::string& what) {
  return core::make_error(core::ErrorCode::io, what + ": " + std::strerror(errno));
}

std::string parent_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Without the directory fsync a crash after rename() can leave the old directory entry.
void fsync_dir(const std::string& path) {
  const int fd = ::open(parent_dir(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

std::atomic<unsigned> temp_counter{0};

}  // namespace

std::string temp_path_for(const std::string& path) {
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(temp_counter.fetch_add(1));
}

void discard_temp_file(const std::string& temp) { (void)::unlink(temp.c_str()); }

namespace {

// The last step of both atomic writers, once the temporary file is synced: it replaces `path`
// (or is removed), then the directory entry is synced.
core::Expected<void> rename_into_place(const std::string& temp, const std::string& path) {
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    auto e = io_error("cannot rename temporary file into place");
    discard_temp_file(temp);
    return e;
  }
  fsync_dir(path);
  return {};
}

}  // namespace

core::Expected<void> commit_temp_file(const std::string& temp, const std::string& path) {
  const int fd = ::open(temp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    auto e = io_error("cannot reopen temporary file " + temp);
    discard_temp_file(temp);
    return e;
  }
  const bool synced = ::fsync(fd) == 0;
  auto sync_error = io_error("fsync failed");
  ::close(fd);
  if (!synced) {
    discard_temp_file(temp);
    return sync_error;
  }
  return rename_into_place(temp, path);
}

core::Expected<void> write_file_atomic(const std::string& path, std::span<const std::byte> bytes) {
  const std::string temp = temp_path_for(path);
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return io_error("cannot create temporary file " + temp);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      auto e = io_error("write failed");
      ::close(fd);
      discard_temp_file(temp);
      return e;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    auto e = io_error("fsync failed");
    ::close(fd);
    discard_temp_file(temp);
    return e;
  }
  if (::close(fd) != 0) {
    auto e = io_error("close failed");
    discard_temp_file(temp);
    return e;
  }
  return rename_into_place(temp, path);
}

core::Expected<std::vector<std::byte>> read_file_bytes(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const auto code = errno == ENOENT ? core::ErrorCode::not_found : core::ErrorCode::io;
    return core::make_error(code, std::string("cannot open: ") + std::strerror(errno));
  }
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return core::make_error(core::ErrorCode::io, "not a regular file");
  }
  // The size comes from the file system, not from the file's contents, so this allocation is
  // bounded by what is really on disk.
  std::vector<std::byte> bytes(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      auto e = io_error("read failed");
      ::close(fd);
      return e;
    }
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  bytes.resize(done);
  return bytes;
}

}  // namespace mimic::checkpoint
