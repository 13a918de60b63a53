// A per-test scratch directory, shared by the module tests' test_support.hpp headers (checkpoint,
// data): <tmp>/<prefix>-<pid>-<suite>-<test>, emptied when made and removed when the process exits.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace test_support {

inline std::string scratch_dir_named(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() /
                   (prefix + "-" + std::to_string(::getpid()) + "-" + info->test_suite_name() + "-" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // Removed when the test process exits (ctest runs one test case per process).
  static std::vector<std::filesystem::path> made;
  static const bool registered = [] {
    std::atexit([] {
      std::error_code ec;
      for (const auto& p : made) std::filesystem::remove_all(p, ec);
    });
    return true;
  }();
  (void)registered;
  made.push_back(dir);
  return dir.string();
}

}  // namespace test_support
