#include <gtest/gtest.h>

#include "png_probe.h"

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
import mimic.core;
import mimic.learners.plot;

namespace plot = mimic::learners::plot;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const auto dir = png_probe::scratch_root() / "runs" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A run folder as `mimic train` writes it: 10 epochs, periodic evaluations every 5, final eval.
fs::path fake_run(const std::string& name, double final_rate) {
  const auto dir = fresh_dir(name);
  std::string csv = "step,epoch,loss,eval_success,eval_reward\n";
  for (int e = 0; e < 10; ++e) {
    csv += std::to_string(7 * (e + 1)) + "," + std::to_string(e) + "," + std::to_string(2.0 - 0.15 * e) + ",";
    csv += (e % 5 == 4) ? std::to_string(0.1 * e) + ",-10\n" : ",\n";
  }
  csv += "-1,-1,nan," + std::to_string(final_rate) + ",-9\n";
  write(dir / "metrics.csv", csv);
  write(dir / "config.json",
        R"({"env": "reacher-v4", "algo": "bc", "policy": "gaussian", "config": {"eval_every_episodes": 20}})");
  write(dir / "eval.json", "{\"success_rate\": " + std::to_string(final_rate) +
                               ", \"wilson_low\": 0.35, \"wilson_high\": 0.54, \"avg_reward_success\": -14, "
                               "\"avg_reward_all\": -19, \"episodes\": 100, \"seed\": 0}");
  return dir;
}

}  // namespace

TEST(Runs, ReadRunCollectsMetricsConfigAndEval) {
  const auto dir = fake_run("a", 0.44);
  auto r = plot::read_run(dir.string());
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(r->name, "a");
  EXPECT_EQ(r->env, "reacher-v4");
  EXPECT_EQ(r->policy, "gaussian");
  EXPECT_EQ(r->periodic_episodes, 20);
  EXPECT_EQ(r->metrics.rows.size(), 10u);
  ASSERT_TRUE(r->final_eval.has_value());
  EXPECT_DOUBLE_EQ(r->final_eval->success_rate, 0.44);
  EXPECT_EQ(r->final_eval->episodes, 100);
  // A trailing slash names the same folder.
  auto s = plot::read_run(dir.string() + "/");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->name, "a");
  // A sweep cell is named with its setting, not just its seed.
  const auto cell = fake_run("expert_episodes=5/seed-2", 0.5);
  auto c = plot::read_run(cell.string());
  ASSERT_TRUE(c);
  EXPECT_EQ(c->name, "expert_episodes=5/seed-2");
}

TEST(Runs, ChartsHoldOneCurvePerRunAndTheFinalPoint) {
  std::vector<plot::RunInfo> runs;
  for (const char* n : {"r0", "r1"}) runs.push_back(*plot::read_run(fake_run(n, 0.5).string()));
  const auto loss = plot::loss_chart(runs);
  ASSERT_EQ(loss.series.size(), 2u);
  EXPECT_EQ(loss.series[1].label, "r1");
  EXPECT_EQ(loss.series[0].x.size(), 10u);
  EXPECT_FALSE(loss.y_log);  // 2.0 .. 0.65 spans less than two decades
  const auto success = plot::success_chart(runs);
  // Per run: the periodic curve (2 points) and the final diamond at the last step.
  ASSERT_EQ(success.series.size(), 4u);
  EXPECT_EQ(success.series[0].x.size(), 2u);
  EXPECT_EQ(success.series[1].x, std::vector<double>{70.0});
  EXPECT_EQ(success.series[1].y_low, std::vector<double>{0.35});
}

TEST(Runs, WriteRunPlotsDrawsBothPngs) {
  const auto dir = fake_run("plots", 0.44);
  ASSERT_TRUE(plot::write_run_plots(dir.string()));
  const auto loss = png_probe::load((dir / "loss.png").string());
  const auto success = png_probe::load((dir / "success.png").string());
  EXPECT_GT(loss.width, 0);
  EXPECT_GT(success.width, 0);
  // The loss curve (tab10 blue) is drawn.
  EXPECT_GT(png_probe::count(loss, 31, 119, 180), 300);
  // No stray temporaries beside the outputs.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 5);
}

TEST(Runs, OverlayHasTwoPanels) {
  const auto a = fake_run("o1", 0.2), b = fake_run("o2", 0.8);
  const auto out = fresh_dir("overlay") / "both.png";
  const std::vector<std::string> dirs = {a.string(), b.string()};
  ASSERT_TRUE(plot::write_overlay_plot(dirs, out.string(), "two runs"));
  const auto img = png_probe::load(out.string());
  EXPECT_EQ(img.width, 2 * plot::Figure{}.panel_width);
  EXPECT_GT(img.height, plot::Figure{}.panel_height);  // the caption line
}

TEST(Runs, MissingOrBrokenFilesNameTheRun) {
  auto a = plot::read_run("/nonexistent/run");
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().describe().find("/nonexistent/run"), std::string::npos);
  const auto dir = fresh_dir("broken");
  auto b = plot::read_run(dir.string());  // no metrics.csv
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().describe().find("metrics.csv"), std::string::npos);
  write(dir / "metrics.csv", "step,loss\n1,0.5\n");
  write(dir / "eval.json", "{not json");
  auto c = plot::read_run(dir.string());
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().describe().find("eval.json"), std::string::npos);
  EXPECT_FALSE(plot::write_run_plots(dir.string()));
  EXPECT_FALSE(fs::exists(dir / "loss.png"));
}
