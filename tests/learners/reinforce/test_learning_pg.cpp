// Learning result of issue 4 §5 for REINFORCE on InvertedPendulum (mean over seeds 0, 1, 2).
#include "../common/run_mimic.h"

TEST(LearningReinforce, Task571PolicyGradient) {
  const auto [success, reward] = learning::mean_over_seeds("main --task policy_gradient", "pg-571");
  EXPECT_GE(success, 0.9);
  EXPECT_GE(reward, 190.0);
}
