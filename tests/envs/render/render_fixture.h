// Hand-built states for the renderer tests: the renderer reads only EnvInfo, EnvSpec and
// EnvData, so no simulator is needed to check what it draws.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace render_fixture {

// Runs `command` and returns its stdout (trimmed), or "" when it failed.
inline std::string run(const std::string& command) {
  std::string out;
  if (std::FILE* p = ::popen(command.c_str(), "r")) {
    char buf[512];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    if (::pclose(p) != 0) return "";
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

inline bool have(const char* tool) { return !run(std::string("command -v ") + tool).empty(); }

}  // namespace render_fixture
