// `mimic sweep`: the grid runs as parallel processes, each cell bitwise the same run made alone;
// CSV rows per cell and per setting; a rerun reuses finished cells; bad input fails up front.
#include <gtest/gtest.h>

#include "extras_fixture.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

std::vector<std::string> sweep_args(const fs::path& out) {
  return {"sweep",     "--env",    "reacher-v4",        "--algo",         "bc",
          "--policy",  "gaussian", "--param",           "num_epochs=2,3", "--seeds",
          "0-1",       "--set",    "expert_episodes=2", "--set",          "eval_episodes=4",
          "--jobs",    "2",        "--caption",         "a test sweep",   "--out",
          out.string()};
}

}  // namespace

TEST(CliSweep, CellsAreBitwiseTheRunsAloneAndRerunsReuseThem) {
  const auto out = extras::scratch() / "sweep";
  auto r = run_mimic::run(sweep_args(out));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = extras::slurp(out / "sweep.csv");
  EXPECT_EQ(count_lines(csv), 5) << csv;  // header + 2 values x 2 seeds
  EXPECT_EQ(csv.rfind("num_epochs,seed,status,success_rate", 0), 0u) << csv;
  EXPECT_NE(csv.find(",episodes,seconds,cpu_seconds,run\n"), std::string::npos) << csv;
  const std::string summary = extras::slurp(out / "summary.csv");
  EXPECT_EQ(count_lines(summary), 3) << summary;
  EXPECT_NE(summary.find("student-t over seeds"), std::string::npos);
  EXPECT_EQ(extras::slurp(out / "sweep.png").rfind("\x89PNG", 0), 0u);
  EXPECT_NE(r.out.find("num_epochs=3"), std::string::npos) << r.out;

  // One cell, alone: the same flags through `mimic train`.
  const auto alone = extras::scratch() / "alone";
  r = run_mimic::run({"train", "--env", "reacher-v4", "--algo", "bc", "--policy", "gaussian", "--set",
                      "expert_episodes=2", "--set", "eval_episodes=4", "--set", "num_epochs=3", "--seed", "1", "--out",
                      alone.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto cell = out / "cells" / "num_epochs=3" / "seed-1";
  ASSERT_TRUE(fs::exists(cell / "final.ckpt"));
  EXPECT_TRUE(extras::slurp(cell / "final.ckpt") == extras::slurp(alone / "final.ckpt")) << "final.ckpt differs";
  EXPECT_EQ(extras::slurp(cell / "metrics.csv"), extras::slurp(alone / "metrics.csv"));
  EXPECT_EQ(extras::slurp(cell / "eval.json"), extras::slurp(alone / "eval.json"));
  EXPECT_EQ(extras::slurp(cell / "stdout.txt"), r.out);  // the handout lines, unchanged
  // A different seed is a different run (the comparison above can fail).
  EXPECT_FALSE(extras::slurp(out / "cells" / "num_epochs=3" / "seed-0" / "final.ckpt") ==
               extras::slurp(alone / "final.ckpt"));

  // Each cell's process times sit beside its run, so a reused cell keeps them.
  const std::string times = extras::slurp(cell / "times.txt");
  EXPECT_EQ(times.rfind("wall_seconds ", 0), 0u) << times;
  EXPECT_NE(times.find("\ncpu_seconds "), std::string::npos) << times;

  // The same command again reuses all four cells and rewrites the same CSV rows (with the times).
  r = run_mimic::run(sweep_args(out));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("4 reused"), std::string::npos) << r.err;
  const std::string again = extras::slurp(out / "summary.csv");
  EXPECT_EQ(again, summary);
  std::string rerun = extras::slurp(out / "sweep.csv"), first = csv;
  for (auto* text : {&rerun, &first}) {
    for (auto at = text->find(",ok,"); at != std::string::npos; at = text->find(",ok,"))
      text->replace(at, 4, ",reused,");
  }
  EXPECT_EQ(rerun, first);
}

TEST(CliSweep, BadInputFailsBeforeAnythingRuns) {
  const auto out = extras::scratch() / "bad-sweep";
  auto args = sweep_args(out);
  auto with = [&](const std::string& flag, const std::string& value) {
    auto a = args;
    const auto it = std::find(a.begin(), a.end(), flag);
    *(it + 1) = value;
    return a;
  };
  auto r = run_mimic::run(with("--param", "no_such_key=1,2"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no_such_key"), std::string::npos) << r.err;
  r = run_mimic::run(with("--param", "num_epochs=two"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("num_epochs"), std::string::npos) << r.err;
  r = run_mimic::run(with("--param", "seed=1,2"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--seeds"), std::string::npos) << r.err;
  r = run_mimic::run(with("--seeds", "4-1"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--seeds"), std::string::npos) << r.err;
  r = run_mimic::run(with("--env", "nowhere"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown env 'nowhere'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}
