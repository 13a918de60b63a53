module;
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <vector>
module mimic.checkpoint;

import mimic.core;

// Path-level wrappers: every error gains the "checkpoint <path>" context exactly once.

namespace mimic::checkpoint {

core::Expected<void> write_checkpoint(const std::string& path, const Checkpoint& ckpt) {
  auto bytes = encode_checkpoint(ckpt);
  if (!bytes) return bytes.error().with_context("checkpoint " + path);
  auto ok = write_file_atomic(path, *bytes);
  if (!ok) return ok.error().with_context("checkpoint " + path);
  return {};
}

core::Expected<Checkpoint> read_checkpoint(const std::string& path) {
  auto bytes = read_file_bytes(path);
  if (!bytes) return bytes.error().with_context("checkpoint " + path);
  auto ckpt = decode_checkpoint(*bytes);
  if (!ckpt) return ckpt.error().with_context("checkpoint " + path);
  return ckpt;
}

core::Expected<Checkpoint> read_checkpoint(const std::string& path, const ArchitectureExpectation& expected) {
  auto ckpt = read_checkpoint(path);
  if (!ckpt) return ckpt;
  auto ok = expect_architecture(*ckpt, expected);
  if (!ok) return ok.error().with_context("checkpoint " + path);
  return ckpt;
}

bool operator==(const Checkpoint& a, const Checkpoint& b) {
  if (a.parameters != b.parameters || a.optimizer.tensors != b.optimizer.tensors ||
      a.optimizer.counters != b.optimizer.counters || a.normalization != b.normalization ||
      a.architecture != b.architecture || a.metadata != b.metadata || a.rng_states.size() != b.rng_states.size())
    return false;
  for (auto ia = a.rng_states.begin(), ib = b.rng_states.begin(); ia != a.rng_states.end(); ++ia, ++ib) {
    if (ia->first != ib->first) return false;
    const auto& x = ia->second;
    const auto& y = ib->second;
    if (x.seed != y.seed || x.stream != y.stream || x.counter != y.counter || x.used != y.used ||
        x.has_spare != y.has_spare || std::memcmp(x.block, y.block, sizeof x.block) != 0 ||
        std::memcmp(&x.spare, &y.spare, sizeof x.spare) != 0)
      return false;
  }
  return true;
}

}  // namespace mimic::checkpoint
