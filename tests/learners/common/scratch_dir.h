// A per-process scratch folder under the temp dir, created empty on first use and removed when the
// test program ends; shared by the binary tests of tests/learners/cli and the plot tests.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <system_error>
#include <utility>

namespace scratch_dir {

// <temp>/<prefix>-<pid>: the first call for a prefix empties and creates it and registers its
// removal with GoogleTest's teardown; later calls return the same folder.
inline std::filesystem::path per_process(const std::string& prefix) {
  static std::map<std::string, std::filesystem::path> made;
  if (const auto it = made.find(prefix); it != made.end()) return it->second;
  auto dir = std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  struct Cleanup : ::testing::Environment {
    std::filesystem::path dir;
    explicit Cleanup(std::filesystem::path d) : dir(std::move(d)) {}
    void TearDown() override {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  ::testing::AddGlobalTestEnvironment(new Cleanup(dir));
  return made[prefix] = dir;
}

}  // namespace scratch_dir
