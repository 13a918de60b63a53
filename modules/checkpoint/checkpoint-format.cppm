module;
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>
export module mimic.checkpoint:format;

import mimic.core;
import :tensor;

export namespace mimic::checkpoint {

/// The checkpoint format version this build writes and the only one it reads.
inline constexpr std::uint32_t kFormatVersion = 1;

/// Optimiser state in generic form: each optimiser names its moment slabs and counters
/// (e.g. tensors "policy.adam.m", "policy.adam.v"; counter "policy.adam.step").
struct OptimizerState {
  std::vector<NamedTensor> tensors;              // (n_tensors), names unique
  std::map<std::string, std::int64_t> counters;  // step counters and other integers
};

/// Everything needed to resume training bitwise or to run a policy: see modules/checkpoint/FORMAT.md.
struct Checkpoint {
  std::vector<NamedTensor> parameters;               // (n_params) model parameters, names unique
  OptimizerState optimizer;                          // empty for inference-only checkpoints
  std::map<std::string, core::RngState> rng_states;  // e.g. "train", "eval", "env"
  std::vector<NamedTensor> normalization;            // e.g. "obs.mean", "obs.std", "action.min"
  std::string architecture;                          // JSON text describing the model
  std::map<std::string, std::string> metadata;       // free-form: "algo", "env", "step", ...
};

/// Bitwise equality of every section (RNG states field by field).
bool operator==(const Checkpoint& a, const Checkpoint& b);

/// What a caller expects a checkpoint to contain before it adopts the weights.
struct ArchitectureExpectation {
  std::string architecture;            // JSON text compared as parsed JSON (key order and spacing ignored); "" = skip
  std::vector<TensorSpec> parameters;  // (n_params) names, dtypes and shapes, any order; empty = skip
};

/// Checks `ckpt` against `expected`; the error (ErrorCode::mismatch) names the first difference,
/// e.g. "architecture mismatch: parameter 'fc0.weight' has shape [256, 11], expected [64, 11]".
core::Expected<void> expect_architecture(const Checkpoint& ckpt, const ArchitectureExpectation& expected);

/// Serialises `ckpt` to bytes (the exact file contents). Fails with ErrorCode::numeric when a
/// float tensor holds NaN/Inf, ErrorCode::invalid_argument on duplicate names or a data size
/// that does not match a shape.
core::Expected<std::vector<std::byte>> encode_checkpoint(const Checkpoint& ckpt);

/// Parses checkpoint bytes; validates header, version, sizes and per-section CRC32 before any
/// allocation. Errors carry no path (read_checkpoint adds it).
core::Expected<Checkpoint> decode_checkpoint(std::span<const std::byte> bytes);

/// Encodes and writes `ckpt` to `path` atomically (temp file + fsync + rename). Errors are one
/// line "checkpoint <path>: <cause>".
core::Expected<void> write_checkpoint(const std::string& path, const Checkpoint& ckpt);

/// Reads and validates the checkpoint at `path`. Any failure (missing, truncated, corrupted,
/// wrong magic/version) is one line "checkpoint <path>: <cause>"; nothing from the file is executed.
core::Expected<Checkpoint> read_checkpoint(const std::string& path);

/// read_checkpoint followed by expect_architecture; a mismatch also names the path.
core::Expected<Checkpoint> read_checkpoint(const std::string& path, const ArchitectureExpectation& expected);

}  // namespace mimic::checkpoint
