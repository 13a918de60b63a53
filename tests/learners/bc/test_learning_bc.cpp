// Learning results of issue 4 §5 for behaviour cloning: the mean `Success rate` of
// `mimic main … --seed 0, 1, 2` must reach the table's bar.
#include "../common/run_mimic.h"

TEST(LearningBc, ReacherGaussian579) {
  EXPECT_GE(learning::mean_over_seeds("main --env reacher --train behavior_cloning --policy gaussian", "bc-reacher").first, 0.44);
}
TEST(LearningBc, PointmazeGaussian579) {
  EXPECT_GE(learning::mean_over_seeds("main --env pointmaze --train behavior_cloning --policy gaussian", "bc-maze-g").first, 0.3);
}
TEST(LearningBc, PointmazeAutoregressive579) {
  EXPECT_GE(learning::mean_over_seeds("main --env pointmaze --train behavior_cloning --policy autoregressive", "bc-maze-ar").first,
            0.84);
}
TEST(LearningBc, Task571) {
  EXPECT_GE(learning::mean_over_seeds("main --task behavior_cloning", "bc-571").first, 0.26);
}
