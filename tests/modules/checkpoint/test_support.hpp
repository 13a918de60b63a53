// Shared helpers for the checkpoint tests: a per-test scratch directory, an independent CRC32
// (so the tests can forge files with valid checksums) and a sample checkpoint.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../../test_scratch.h"
import mimic.checkpoint;
import mimic.core;

namespace test_support {

inline std::string scratch_dir() { return test_scratch::per_test("mimic-ckpt"); }

inline std::vector<std::byte> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(c.size());
  if (!c.empty()) std::memcpy(out.data(), c.data(), c.size());
  return out;
}

inline void spit(const std::string& path, const std::vector<std::byte>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Bitwise CRC-32 (IEEE, reflected 0xEDB88320), the same function zlib computes.
inline std::uint32_t crc32(const std::byte* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= static_cast<std::uint32_t>(p[i]);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

template <class T>
void poke(std::vector<std::byte>& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}
template <class T>
T peek(const std::vector<std::byte>& b, std::size_t at) {
  T v{};
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

inline mimic::checkpoint::Checkpoint sample_checkpoint() {
  using mimic::checkpoint::NamedTensor;
  mimic::checkpoint::Checkpoint c;
  std::vector<float> w(6 * 11);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 0.01f * static_cast<float>(i) - 0.3f;
  const std::vector<float> b = {0.5f, -0.25f, 0.f, 1e-30f, -0.f, 3.f};
  c.parameters.push_back(NamedTensor::from_f32("trunk.0.weight", {6, 11}, w));
  c.parameters.push_back(NamedTensor::from_f32("trunk.0.bias", {6}, b));
  c.optimizer.tensors.push_back(NamedTensor::from_f32("adam.m", {72}, std::vector<float>(72, 0.125f)));
  c.optimizer.tensors.push_back(NamedTensor::from_f64("adam.v", {2, 36}, std::vector<double>(72, 1e-300)));
  c.optimizer.counters["adam.step"] = 200;
  c.optimizer.counters["epoch"] = -3;
  mimic::core::Rng rng(1234, 7);
  (void)rng.normal();  // leaves a spare normal and a half-used block in the state
  c.rng_states["train"] = rng.state();
  c.rng_states["eval"] = mimic::core::Rng(99).state();
  const std::vector<double> mean = {0.1, 0.2, -0.3};
  c.normalization.push_back(NamedTensor::from_f64("obs.mean", {3}, mean));
  const std::vector<std::int64_t> ids = {1, 2, 3};
  c.normalization.push_back(NamedTensor::from_i64("ids", {3}, ids));
  const std::vector<std::uint8_t> mask = {0, 1, 255};
  c.normalization.push_back(NamedTensor::from_u8("mask", {1, 3}, mask));
  c.architecture = R"({"policy":"mlp","obs_dim":11,"act_dim":2,"hidden":[6]})";
  c.metadata["env"] = "reacher-v4";
  c.metadata["note"] = std::string("bytes \0 and \xff ok", 16);
  return c;
}

}  // namespace test_support
