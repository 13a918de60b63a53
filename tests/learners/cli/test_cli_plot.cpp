// `mimic plot`: redraws a run's PNGs from metrics.csv and overlays several runs.
#include <gtest/gtest.h>

#include "extras_fixture.h"

#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace {
// A PNG starts with its 8-byte signature.
bool is_png(const fs::path& p) { return extras::slurp(p).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }
}  // namespace

TEST(CliPlot, EveryTrainingRunWritesItsPlots) {
  const auto run = extras::tiny_run("gaussian", "plot-own", 4);
  EXPECT_TRUE(is_png(run / "loss.png"));
  EXPECT_TRUE(is_png(run / "success.png"));
}

TEST(CliPlot, RedrawsARunAndOverlaysSeveral) {
  const auto a = extras::tiny_run("gaussian", "plot-a", 4);
  const auto b = extras::tiny_run("mlp", "plot-b", 4);
  fs::remove(a / "loss.png");
  fs::remove(a / "success.png");
  auto r = run_mimic::run({"plot", a.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(is_png(a / "loss.png"));
  EXPECT_TRUE(is_png(a / "success.png"));
  const auto out = extras::scratch() / "both.png";
  r = run_mimic::run({"plot", a.string(), b.string(), "--out", out.string(), "--caption", "gaussian vs mlp"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(is_png(out));
  EXPECT_NE(r.out.find("2 runs"), std::string::npos);
  // Without --out, several runs overlay next to the first one.
  r = run_mimic::run({"plot", a.string(), b.string(), "--no-redraw"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(is_png(extras::scratch() / "overlay.png"));
}

TEST(CliPlot, BadFolderIsExitTwoBeforeAnyWrite) {
  const auto a = extras::tiny_run("gaussian", "plot-a", 4);
  const auto out = extras::scratch() / "never.png";
  const auto missing = (extras::scratch() / "no-run").string();
  const auto r = run_mimic::run({"plot", a.string(), missing, "--out", out.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}
