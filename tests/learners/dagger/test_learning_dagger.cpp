// Learning results of issue 4 §5 for DAgger (mean over seeds 0, 1, 2).
#include "../common/run_mimic.h"

TEST(LearningDagger, ReacherGaussian579) {
  EXPECT_GE(learning::mean_over_seeds("main --env reacher --train dagger --policy gaussian", "dagger-reacher").first,
            0.95);
}
TEST(LearningDagger, PointmazeGaussian579) {
  EXPECT_GE(learning::mean_over_seeds("main --env pointmaze --train dagger --policy gaussian", "dagger-maze-g").first,
            0.9);
}
TEST(LearningDagger, PointmazeAutoregressive579) {
  EXPECT_GE(
      learning::mean_over_seeds("main --env pointmaze --train dagger --policy autoregressive", "dagger-maze-ar").first,
      0.9);
}
TEST(LearningDagger, Task571) { EXPECT_GE(learning::mean_over_seeds("main --task dagger", "dagger-571").first, 0.95); }
