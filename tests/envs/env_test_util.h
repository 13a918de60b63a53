// Helpers shared by the env tests (Reacher, InvertedPendulum, PointMaze): a golden-CSV reader, the
// golden folder, and the two-process determinism check.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace envtest {

// A golden CSV: the header's column names and the rows as doubles ("nan" -> NaN). Empty when the
// file is missing.
struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  int col(const std::string& name) const {
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == name) return static_cast<int>(k);
    }
    std::fprintf(stderr, "golden csv: no column %s\n", name.c_str());
    std::abort();
  }
  double at(std::size_t row, const std::string& name) const { return rows[row][col(name)]; }
};

inline Csv read_csv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return csv;
  std::stringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) csv.names.push_back(cell);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream row(line);
    std::vector<double> values;
    for (std::string cell; std::getline(row, cell, ',');) {
      values.push_back(cell == "nan" ? std::nan("") : std::strtod(cell.c_str(), nullptr));
    }
    csv.rows.push_back(values);
  }
  return csv;
}

inline std::string golden(const std::string& file) { return std::string(MIMIC_TESTDATA) + "/golden/" + file; }

inline std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return {};
  buf[n] = '\0';
  return buf;
}

// The two-process determinism check, from inside the running test. In the parent it runs this test
// binary again, filtered to the current test, with MIMIC_HASH_CHILD=1, and returns the value the
// child printed as "HASH=<u64>" (0 if none). In that child it prints `hash` and returns nullopt:
// the test then returns at once. One test is both halves, so no helper test shows up as skipped.
inline std::optional<std::uint64_t> hash_in_child_process(std::uint64_t hash) {
  if (std::getenv("MIMIC_HASH_CHILD") != nullptr) {
    std::printf("HASH=%llu\n", static_cast<unsigned long long>(hash));
    std::fflush(stdout);
    return std::nullopt;
  }
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string filter = std::string(info->test_suite_name()) + "." + info->name();
  const std::string cmd = "MIMIC_HASH_CHILD=1 '" + self_exe() + "' --gtest_filter=" + filter + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return 0;
  std::uint64_t child = 0;
  char line[512];
  while (std::fgets(line, sizeof(line), pipe)) {
    unsigned long long v = 0;
    if (std::sscanf(line, "HASH=%llu", &v) == 1) child = v;
  }
  pclose(pipe);
  return child;
}

}  // namespace envtest
