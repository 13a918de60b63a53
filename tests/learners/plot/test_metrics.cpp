#include <gtest/gtest.h>

#include <cmath>
#include <string>
import mimic.core;
import mimic.learners.plot;

namespace plot = mimic::learners::plot;

TEST(Metrics, ParsesTrainingRowsAndTheFinalEvaluation) {
  const std::string csv =
      "step,epoch,loss,eval_success,eval_reward\n"
      "7,0,1.5,,\n"
      "14,1,1.25,0.4,-12.5\n"
      "-1,-1,nan,0.44,-19.48\n";
  auto m = plot::parse_metrics_csv(csv, "m.csv");
  ASSERT_TRUE(m) << m.error().describe();
  ASSERT_EQ(m->rows.size(), 2u);
  EXPECT_EQ(m->rows[0].step, 7);
  EXPECT_EQ(m->rows[1].epoch, 1);
  EXPECT_DOUBLE_EQ(m->rows[1].loss, 1.25);
  EXPECT_TRUE(std::isnan(m->rows[0].eval_success));
  EXPECT_DOUBLE_EQ(m->rows[1].eval_success, 0.4);
  ASSERT_TRUE(m->final_eval.has_value());
  EXPECT_DOUBLE_EQ(m->final_eval->eval_success, 0.44);
  EXPECT_EQ(m->last_step(), 14);
}

TEST(Metrics, ColumnsAreFoundByName) {
  auto m = plot::parse_metrics_csv("loss,extra,step\n0.5,x,3\n", "m.csv");
  ASSERT_TRUE(m) << m.error().describe();
  ASSERT_EQ(m->rows.size(), 1u);
  EXPECT_EQ(m->rows[0].step, 3);
  EXPECT_DOUBLE_EQ(m->rows[0].loss, 0.5);
  EXPECT_TRUE(std::isnan(m->rows[0].eval_success));
}

TEST(Metrics, BadInputNamesFileLineAndColumn) {
  auto a = plot::parse_metrics_csv("", "runs/a/metrics.csv");
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().describe().find("runs/a/metrics.csv"), std::string::npos);
  auto b = plot::parse_metrics_csv("epoch,loss\n0,1\n", "m.csv");
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().describe().find("step"), std::string::npos);
  auto c = plot::parse_metrics_csv("step,loss\n1,0.5\n2,abc\n", "m.csv");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().describe().find("line 3"), std::string::npos);
  EXPECT_NE(c.error().describe().find("loss"), std::string::npos);
  auto d = plot::parse_metrics_csv("step,loss,eval_success\n1,0.5\n", "m.csv");
  ASSERT_FALSE(d);
  auto e = plot::read_metrics_csv("/nonexistent/metrics.csv");
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, mimic::core::ErrorCode::not_found);
}
