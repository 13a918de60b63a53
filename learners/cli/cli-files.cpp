module;
#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
module mimic.learners.cli;
import mimic.core;

namespace mimic::learners::cli {
namespace fs = std::filesystem;

namespace {

core::Error io_error(const std::string& path, const std::string& what) {
  return core::make_error(core::ErrorCode::io, what).with_context(path);
}

// "out/" and "out" name the same directory; the temp sibling must not live inside it.
std::string strip_trailing_slashes(std::string path) {
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

}  // namespace

core::Expected<AtomicOutput> AtomicOutput::create(std::string path, bool directory) {
  if (path.empty()) return core::make_error(core::ErrorCode::invalid_argument, "empty output path");
  const fs::path target(strip_trailing_slashes(path));
  std::error_code ec;
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) return io_error(path, "cannot create directory " + parent.string() + ": " + ec.message());
  if (directory) {
    if (fs::exists(target, ec)) {
      if (!fs::is_directory(target, ec)) return io_error(path, "exists and is not a directory");
      if (!fs::is_empty(target, ec)) return io_error(path, "directory exists and is not empty");
    }
  } else if (fs::is_directory(target, ec)) {
    return io_error(path, "is a directory");
  }
  AtomicOutput out;
  out.path_ = std::move(path);
  out.directory_ = directory;
  out.temp_ = (parent / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()))).string();
  fs::remove_all(out.temp_, ec);  // a stale temp of an earlier, killed process with our pid
  if (directory) {
    fs::create_directory(out.temp_, ec);
    if (ec) return io_error(out.path_, "cannot create temporary directory: " + ec.message());
  }
  out.live_ = true;
  return out;
}

AtomicOutput::AtomicOutput(AtomicOutput&& other) noexcept
    : path_(std::move(other.path_)), temp_(std::move(other.temp_)), directory_(other.directory_), live_(other.live_) {
  other.live_ = false;
}

AtomicOutput& AtomicOutput::operator=(AtomicOutput&& other) noexcept {
  if (this != &other) {
    discard();
    path_ = std::move(other.path_);
    temp_ = std::move(other.temp_);
    directory_ = other.directory_;
    live_ = other.live_;
    other.live_ = false;
  }
  return *this;
}

AtomicOutput::~AtomicOutput() { discard(); }

void AtomicOutput::discard() {
  if (!live_) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
  live_ = false;
}

core::Expected<void> AtomicOutput::commit() {
  core::check(live_, "AtomicOutput::commit: nothing to commit");
  const std::string target = strip_trailing_slashes(path_);
  std::error_code ec;
  if (!fs::exists(temp_, ec)) return io_error(path_, "the writer produced no output");
  // rename(2) replaces a file or an empty directory in one step.
  if (::rename(temp_.c_str(), target.c_str()) != 0) {
    const std::string cause = std::strerror(errno);
    discard();
    return io_error(path_, "cannot rename into place: " + cause);
  }
  live_ = false;
  return {};
}

core::Expected<void> write_text_atomic(const std::string& path, std::string_view text) {
  auto out = AtomicOutput::create(path, false);
  if (!out) return out.error();
  {
    std::ofstream file(out->temp_path(), std::ios::binary | std::ios::trunc);
    if (!file) return io_error(path, std::string("cannot open for writing: ") + std::strerror(errno));
    file.write(text.data(), static_cast<std::streamsize>(text.size()));
    file.flush();
    if (!file) return io_error(path, "write failed");
  }
  return out->commit();
}

core::Expected<std::string> read_text(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return core::make_error(core::ErrorCode::not_found, "no such file").with_context(path);
    return io_error(path, std::string("cannot open: ") + std::strerror(errno));
  }
  std::ostringstream content;
  content << file.rdbuf();
  if (file.bad()) return io_error(path, "read failed");
  return content.str();
}

}  // namespace mimic::learners::cli
