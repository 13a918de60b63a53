// Scratch folders for the tests, emptied when made and removed when the test process exits:
// per_test for the module tests (one folder per test case), per_process for the binary and plot
// tests that share one folder across their cases.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <system_error>
#include <vector>

namespace test_scratch {

// <temp>/<name>, emptied and created now, removed at exit.
inline std::filesystem::path fresh(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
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
  return dir;
}

// <temp>/<prefix>-<pid>-<suite>-<test> for the running test case.
inline std::string per_test(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return fresh(prefix + "-" + std::to_string(::getpid()) + "-" + info->test_suite_name() + "-" + info->name()).string();
}

// <temp>/<prefix>-<pid>: made by the first call for a prefix; later calls return the same folder.
inline std::filesystem::path per_process(const std::string& prefix) {
  static std::map<std::string, std::filesystem::path> made;
  if (const auto it = made.find(prefix); it != made.end()) return it->second;
  return made[prefix] = fresh(prefix + "-" + std::to_string(::getpid()));
}

}  // namespace test_scratch
