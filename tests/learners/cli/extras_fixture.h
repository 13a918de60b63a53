// Shared by the export / plot / sweep / resume binary tests: a per-process scratch folder
// (removed at exit) and a tiny training run made with the built `mimic` binary.
#pragma once
#include <gtest/gtest.h>

#include "../../test_scratch.h"
#include "run_mimic.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace extras {

inline std::filesystem::path scratch() { return test_scratch::per_process("mimic-cli-extras"); }

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Flags of a run that takes well under a second: 2 demonstration episodes, few epochs, 4 eval episodes.
inline std::vector<std::string> tiny_train(const std::string& policy, const std::string& out, int epochs = 3) {
  return {"train",
          "--env",
          "reacher-v4",
          "--algo",
          "bc",
          "--policy",
          policy,
          "--expert-episodes",
          "2",
          "--set",
          "num_epochs=" + std::to_string(epochs),
          "--set",
          "eval_episodes=4",
          "--out",
          out};
}

// Trains once per (policy, name) and returns the run folder.
inline std::filesystem::path tiny_run(const std::string& policy, const std::string& name, int epochs = 3) {
  const auto dir = scratch() / name;
  if (!std::filesystem::exists(dir / "final.ckpt")) {
    const auto r = run_mimic::run(tiny_train(policy, dir.string(), epochs));
    EXPECT_EQ(r.status, 0) << r.err;
  }
  return dir;
}

}  // namespace extras
