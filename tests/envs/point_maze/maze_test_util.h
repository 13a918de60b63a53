// Helpers for the PointMaze tests: a golden-CSV reader, the path of the running test binary and
// the child-process hash used by the two-process determinism check.
#pragma once
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mazetest {

// A golden CSV: column names and rows as doubles ("nan" -> NaN). Empty when the file is missing.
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

// Runs this binary again with `filter` and MIMIC_MAZE_HASH_CHILD=1; returns what it prints as
// "HASH=<u64>" (0 if nothing).
inline std::uint64_t child_hash(const std::string& filter) {
  const std::string cmd = "MIMIC_MAZE_HASH_CHILD=1 '" + self_exe() + "' --gtest_filter=" + filter + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return 0;
  std::uint64_t hash = 0;
  char line[512];
  while (std::fgets(line, sizeof(line), pipe)) {
    unsigned long long v = 0;
    if (std::sscanf(line, "HASH=%llu", &v) == 1) hash = v;
  }
  pclose(pipe);
  return hash;
}

inline bool is_hash_child() { return std::getenv("MIMIC_MAZE_HASH_CHILD") != nullptr; }

}  // namespace mazetest
