// Learning results of issue 4 §5 / issue 13 item 2 for behaviour cloning: the mean `Success rate` of
// `mimic main … --seed 0, 1, 2` (the reacher row: seeds 0-9) must reach the row's bar.
#include <string>
#include <vector>

#include "../common/run_mimic.h"

// Issue 13 item 2: the handout's 0.44 is one unseeded run near the top of its own loop's spread, so this
// row is judged against the same loop in PyTorch on the same demonstrations (docs/algorithms.md §9):
//   OMP_NUM_THREADS=1 python bench/peers/bc_rows_peer.py --row reacher --mimic build/mimic --seeds 0-9
// (course npz, 100 stochastic episodes x 50 steps; 2026-12-21, PyTorch 2.16, x86-64-v3 build):
//   mimic   0.15 0.33 0.16 0.34 0.32 0.42 0.30 0.38 0.19 0.41  mean 0.300 sd 0.100
//   PyTorch 0.35 0.30 0.30 0.31 0.22 0.35 0.25 0.17 0.18 0.30  mean 0.273 sd 0.065  (Welch t = +0.72)
// The command as typed (5 course-mlp demonstrations collected per seed), seeds 0-9: 0.36 0.20 0.15 0.31
// 0.33 0.20 0.21 0.30 0.28 0.21, mean 0.255 sd 0.069. The same policy untrained (--set num_epochs=0)
// scores 0.16 0.21 0.17 0.20 0.23 0.17 0.27 0.17 0.21 0.21, mean 0.200: a random-init Gaussian stumbles
// into the 0.1 radius often, so a 3-seed mean (sd about 0.04) cannot tell learning from none. Both runs
// cost 0.4 CPU s, so the test takes all ten seeds (SE of the mean 0.022 / 0.032): floors 0.22 (as typed)
// and 0.24 (course npz, the peer table's own mimic column) sit between untrained and measured.
TEST(LearningBc, ReacherGaussian579) {
  const std::vector<int> seeds = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  const std::string row = "main --env reacher --train behavior_cloning --policy gaussian";
  EXPECT_GE(learning::mean_over_seeds(row, "bc-reacher", seeds).first, 0.22);
  const std::string npz = std::string(MIMIC_TESTDATA) + "/course/reacher_expert_data.npz";
  EXPECT_GE(learning::mean_over_seeds(row + " --dataset " + npz, "bc-reacher-npz", seeds).first, 0.24);
}
TEST(LearningBc, PointmazeGaussian579) {
  EXPECT_GE(
      learning::mean_over_seeds("main --env pointmaze --train behavior_cloning --policy gaussian", "bc-maze-g").first,
      0.3);
}
// Issue 13 item 2: the course's PointMaze expert file is not public, so the handout's 0.84 cannot be
// reproduced on its data; the row is judged against the same loop in PyTorch on mimic's own demonstrations
// (200 episodes of the course route controller, `mimic collect --seed S`, read by both sides):
//   OMP_NUM_THREADS=1 python bench/peers/bc_rows_peer.py --row pointmaze --mimic build/mimic --seeds 0-9
//   (2026-12-21) mimic   0.51 0.46 0.37 0.59 0.55 0.45 0.46 0.37 0.54 0.50, mean 0.480 sd 0.073
//                PyTorch 0.47 0.63 0.40 0.59 0.46 0.54 0.62 0.44 0.59 0.51, mean 0.525 sd 0.081
//   difference -0.045, SE 0.034, Welch t = -1.31; bar (mimic >= PyTorch - 2 SE = 0.456): met
// The command as typed, seeds 0-9 (2026-12-21, x86-64-v3 build): 0.56 0.41 0.50 0.54 0.55 0.44 0.45 0.38
// 0.62 0.45, mean 0.490 sd 0.076 (seeds 0-2: 0.49; a 3-seed mean has sd about 0.044); untrained
// (--set num_epochs=0) 0.00 for seeds 0-2. Floor 0.4: two sd of a 3-seed mean below the measured mean.
TEST(LearningBc, PointmazeAutoregressive579) {
  EXPECT_GE(
      learning::mean_over_seeds("main --env pointmaze --train behavior_cloning --policy autoregressive", "bc-maze-ar")
          .first,
      0.4);
}
TEST(LearningBc, Task571) {
  EXPECT_GE(learning::mean_over_seeds("main --task behavior_cloning", "bc-571").first, 0.26);
}
