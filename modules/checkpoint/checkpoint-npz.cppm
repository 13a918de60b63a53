module;
#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <vector>
export module mimic.checkpoint:npz;

import mimic.core;
import :tensor;

export namespace mimic::checkpoint {

/// One tensor as a NumPy .npy v1.0 file (C order, little-endian; u8 is written as '|u1').
std::vector<std::byte> encode_npy(const NamedTensor& tensor);

/// Parses a .npy file into a tensor called `name`. Accepts descr <f4 <f8 <i8 |u1 |b1 (bool
/// becomes u8) and <i4 (widened to i64); rejects big-endian and Fortran-order arrays, and any
/// header whose shape does not match the data size, with a one-line reason.
core::Expected<NamedTensor> decode_npy(std::span<const std::byte> bytes, std::string name);

/// Writes `tensors` as a NumPy .npz (a zip of "<name>.npy" members, stored uncompressed like
/// numpy.savez), atomically; numpy.load(path)[name] returns each array. Names must be unique.
core::Expected<void> write_npz(const std::string& path, std::span<const NamedTensor> tensors);

/// Reads every ".npy" member of a .npz (numpy.savez or savez_compressed) in archive order; the
/// member name without ".npy" becomes the tensor name. Sizes are validated against the archive
/// before allocating and every member's CRC is checked. Errors: "<path>: <cause>".
core::Expected<std::vector<NamedTensor>> read_npz(const std::string& path);

/// Writes `tensors` as .safetensors (u64 header length, JSON header with dtype/shape/
/// data_offsets and optional "__metadata__", then the raw little-endian data), atomically.
core::Expected<void> write_safetensors(const std::string& path, std::span<const NamedTensor> tensors,
                                       const std::map<std::string, std::string>& metadata = {});

/// Reads a .safetensors file written by any writer (F32, F64, I64, U8, BOOL→u8), validating
/// that the offsets tile the data buffer exactly. `metadata`, if given, receives "__metadata__".
core::Expected<std::vector<NamedTensor>> read_safetensors(const std::string& path,
                                                          std::map<std::string, std::string>* metadata = nullptr);

}  // namespace mimic::checkpoint
