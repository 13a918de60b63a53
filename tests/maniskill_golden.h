// Readers for the ManiSkill 3.0.1 reference data in tests/testdata/maniskill/golden (README.md
// there documents every column and key): the golden trajectory CSVs and constants.txt. Shared by
// the physics and the env tests (include before any import).
#pragma once
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace msgolden {

inline std::string golden_dir() { return std::string(MIMIC_TESTDATA) + "/maniskill/golden"; }

/// One golden run: named columns, one value per control step (row 0 = the initial state).
struct Run {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;  // (steps + 1) x columns

  int col(const std::string& name) const {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return static_cast<int>(k);
    throw std::runtime_error("golden run has no column " + name);
  }
  bool has(const std::string& name) const {
    for (const auto& n : names)
      if (n == name) return true;
    return false;
  }
  double at(int row, const std::string& name) const { return rows.at(row).at(col(name)); }
  /// `count` consecutive columns prefix0, prefix1, ... of a row.
  std::vector<double> vec(int row, const std::string& prefix, int count) const {
    std::vector<double> out;
    for (int k = 0; k < count; ++k) out.push_back(at(row, prefix + std::to_string(k)));
    return out;
  }
  int steps() const { return static_cast<int>(rows.size()) - 1; }
};

/// Loads <golden>/<relative> ("pushcube/pd_ee_delta_pos/plus_x.csv").
inline Run load_run(const std::string& relative) {
  std::ifstream in(golden_dir() + "/" + relative);
  if (!in) throw std::runtime_error("cannot open golden run " + relative);
  Run run;
  std::string line;
  std::getline(in, line);
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) run.names.push_back(name);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::strtod(cell.c_str(), nullptr));
    run.rows.push_back(std::move(row));
  }
  return run;
}

/// constants.txt: key -> numbers (lines whose values are not numbers, like `links`, are skipped).
inline std::map<std::string, std::vector<double>> load_constants() {
  std::ifstream in(golden_dir() + "/constants.txt");
  if (!in) throw std::runtime_error("cannot open constants.txt");
  std::map<std::string, std::vector<double>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(": ");
    if (colon == std::string::npos) continue;
    std::stringstream values(line.substr(colon + 2));
    std::vector<double> v;
    for (std::string tok; values >> tok;) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str()) {
        v.clear();
        break;
      }
      v.push_back(x);
    }
    if (!v.empty()) out[line.substr(0, colon)] = v;
  }
  return out;
}

}  // namespace msgolden
