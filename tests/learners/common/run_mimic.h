// Runs the `mimic` binary of this build and parses the course summary lines; shared by the
// learning tests (ctest label `learning`). Each run writes under a fresh folder in the build dir.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace learning {

struct Summary {
  double success_rate = -1;
  double avg_reward_all = 0;
  int summary_lines = 0;  // how many "Success rate:" lines stdout had (must be exactly 1)
  int exit_code = -1;
};

inline std::string mimic_binary() { return std::string(MIMIC_BINARY_DIR) + "/mimic"; }

// Runs `mimic <args> --seed S --out <build>/learning-runs/<tag>-S` from the build dir.
inline Summary run_mimic(const std::string& args, int seed, const std::string& tag) {
  const std::string out = std::string(MIMIC_BINARY_DIR) + "/learning-runs/" + tag + "-" + std::to_string(seed);
  const std::string cmd =
      mimic_binary() + " " + args + " --seed " + std::to_string(seed) + " --out " + out + " 2>/dev/null";
  Summary s;
  std::FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return s;
  char line[512];
  while (std::fgets(line, sizeof line, pipe)) {
    const std::string l(line);
    if (l.rfind("Success rate:  ", 0) == 0) {
      s.success_rate = std::atof(l.c_str() + 15);
      ++s.summary_lines;
    } else if (l.rfind("Average reward (all):  ", 0) == 0) {
      s.avg_reward_all = std::atof(l.c_str() + 23);
    }
  }
  const int status = pclose(pipe);
  s.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return s;
}

// Mean success rate (and mean average reward) of `mimic <args>` over the given seeds; every run
// must exit 0 and print the summary exactly once.
inline std::pair<double, double> mean_over_seeds(const std::string& args, const std::string& tag,
                                                 const std::vector<int>& seeds = {0, 1, 2}) {
  double sr = 0, rw = 0;
  for (int seed : seeds) {
    const Summary s = run_mimic(args, seed, tag);
    EXPECT_EQ(s.exit_code, 0) << args << " --seed " << seed;
    EXPECT_EQ(s.summary_lines, 1) << args << " --seed " << seed;
    std::printf("mimic %s --seed %d: success %.2f, avg reward (all) %.4f\n", args.c_str(), seed, s.success_rate,
                s.avg_reward_all);
    sr += s.success_rate / seeds.size();
    rw += s.avg_reward_all / seeds.size();
  }
  return {sr, rw};
}

}  // namespace learning
