module;
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "event.pb.h"
module mimic.learners.tensorboard;
import mimic.core;

namespace mimic::learners::tensorboard {
namespace {

namespace pb = mimic::tensorboard::proto;

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::span<const std::byte> bytes_of(std::string_view s) { return std::as_bytes(std::span(s.data(), s.size())); }

void put_le(std::string& out, std::uint64_t v, int n) {
  for (int k = 0; k < n; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xFFu));
}

std::uint64_t get_le(const char* p, int n) {
  std::uint64_t v = 0;
  for (int k = 0; k < n; ++k) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(p[k])) << (8 * k);
  return v;
}

// TFRecord framing: uint64 length, masked CRC32C of those 8 bytes, the data, masked CRC32C of it.
void frame(std::string& out, const pb::Event& event) {
  const std::string data = event.SerializeAsString();
  std::string len;
  put_le(len, data.size(), 8);
  out += len;
  put_le(out, masked_crc32c(bytes_of(len)), 4);
  out += data;
  put_le(out, masked_crc32c(bytes_of(data)), 4);
}

std::atomic<int> g_files{0};  // event files opened by this process, for unique names

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "localhost";
  return buf;
}

}  // namespace

core::Expected<EventWriter> EventWriter::open(const std::string& dir, std::int64_t restart_step) {
  const double t = now_seconds();
  EventWriter w;
  w.path_ = dir + "/events.out.tfevents." + std::to_string(static_cast<long long>(t)) + "." + host_name() + "." +
            std::to_string(static_cast<long long>(getpid())) + "." + std::to_string(g_files++);
  w.file_ = std::fopen(w.path_.c_str(), "wb");
  if (w.file_ == nullptr) {
    return core::make_error(core::ErrorCode::io, std::string("cannot create: ") + std::strerror(errno))
        .with_context(w.path_);
  }
  pb::Event version;
  version.set_wall_time(t);
  version.set_file_version("brain.Event:2");
  frame(w.pending_, version);
  if (restart_step >= 0) {
    pb::Event start;
    start.set_wall_time(t);
    start.set_step(restart_step);
    start.mutable_session_log()->set_status(pb::SessionLog::START);
    frame(w.pending_, start);
  }
  if (auto ok = w.flush(); !ok) return ok.error();
  return w;
}

EventWriter::EventWriter(EventWriter&& other) noexcept
    : path_(std::move(other.path_)), file_(std::exchange(other.file_, nullptr)), pending_(std::move(other.pending_)) {}

EventWriter& EventWriter::operator=(EventWriter&& other) noexcept {
  if (this != &other) {
    if (file_ != nullptr) {
      (void)flush();
      std::fclose(file_);
    }
    path_ = std::move(other.path_);
    file_ = std::exchange(other.file_, nullptr);
    pending_ = std::move(other.pending_);
  }
  return *this;
}

EventWriter::~EventWriter() {
  if (file_ == nullptr) return;
  (void)flush();
  std::fclose(file_);
}

void EventWriter::scalar(std::string_view tag, std::int64_t step, double value) {
  pb::Event e;
  e.set_wall_time(now_seconds());
  e.set_step(step);
  pb::SummaryValue* v = e.mutable_summary()->add_value();
  v->set_tag(std::string(tag));
  v->set_simple_value(static_cast<float>(value));
  frame(pending_, e);
}

core::Expected<void> EventWriter::flush() {
  if (file_ == nullptr) return core::make_error(core::ErrorCode::io, "event file is closed").with_context(path_);
  if (!pending_.empty() && std::fwrite(pending_.data(), 1, pending_.size(), file_) != pending_.size()) {
    return core::make_error(core::ErrorCode::io, "write failed").with_context(path_);
  }
  pending_.clear();
  if (std::fflush(file_) != 0) return core::make_error(core::ErrorCode::io, "flush failed").with_context(path_);
  return {};
}

core::Expected<EventFile> read_event_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::make_error(core::ErrorCode::not_found, "cannot open").with_context(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  EventFile out;
  std::size_t at = 0;
  for (int record = 0; at < s.size(); ++record) {
    auto bad = [&](const std::string& what) {
      return core::make_error(core::ErrorCode::corrupt, "record " + std::to_string(record) + ": " + what)
          .with_context(path);
    };
    if (s.size() - at < 12) return bad("truncated header");
    const std::uint64_t len = get_le(s.data() + at, 8);
    if (get_le(s.data() + at + 8, 4) != masked_crc32c(bytes_of(std::string_view(s).substr(at, 8))))
      return bad("length CRC mismatch");
    if (s.size() - at - 12 < len + 4) return bad("truncated data");
    const std::string_view data = std::string_view(s).substr(at + 12, len);
    if (get_le(s.data() + at + 12 + len, 4) != masked_crc32c(bytes_of(data))) return bad("data CRC mismatch");
    pb::Event e;
    if (!e.ParseFromArray(data.data(), static_cast<int>(data.size()))) return bad("not an Event proto");
    if (e.has_file_version()) out.file_version = e.file_version();
    if (e.has_session_log() && e.session_log().status() == pb::SessionLog::START) out.restarts.push_back(e.step());
    if (e.has_summary()) {
      for (const auto& v : e.summary().value())
        out.scalars.push_back({v.tag(), e.step(), v.simple_value(), e.wall_time()});
    }
    at += 12 + len + 4;
  }
  return out;
}

}  // namespace mimic::learners::tensorboard
