#include <gtest/gtest.h>

#include <sstream>
#include <string>
import mimic.core;
import mimic.policies;
import mimic.learners.diffusion;

// End-to-end learning check with a shortened budget (label learning): the course recipe on
// pointmaze-course — expert demonstrations, training, and a batched DDIM-10 evaluation — must
// reach most of the goals. The full defaults (`mimic main --env pointmaze --train diffusion
// --policy diffusion`: 200 demonstrations, DDPM-100, 100 episodes) are reported in the closing
// note, not asserted here.
using namespace mimic;
namespace ld = mimic::learners::diffusion;

// Budget: 100 demonstrations, the recipe's 6 epochs (936 steps of batch 128), DDIM-10 on 20
// episodes. Measured (seed 0, this configuration via `diffusion_experiment env=pointmaze-course
// recipe=course demos=100 epochs=6 sampler=ddim steps=10 eval_episodes=20 seed=0`): success 0.95
// (19/20); 112–138 s of CPU on one core (5.5 min wall at load 6 as a ctest binary). Periodic
// evaluations of the same run gave 0.05 / 0.20 / 0.85 / 0.80 / 1.00 after 1–5 epochs, so the 0.8
// bar fails on a recipe that converges much more slowly; session 1's 3-epoch budget (0.45) sat on
// the steep part of that curve.
TEST(DiffusionLearning, CourseRecipeReachesTheGoalOnPointmazeCourse) {
  ld::RunOptions o;
  o.env = "pointmaze-course";
  o.recipe = ld::course_recipe();
  o.recipe.epochs = 6;
  o.demo_episodes = 100;
  o.eval_episodes = 20;
  o.sampler = policies::SamplerKind::ddim;
  o.sampling_steps = 10;
  o.seed = 0;
  o.print_tests = false;
  std::ostringstream out, log;
  auto r = ld::run(o, out, log);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_GE(r->eval.success_rate, 0.8) << out.str() << log.str();
  EXPECT_NE(out.str().find("Success rate:  "), std::string::npos);
  EXPECT_LT(r->final_loss, 0.35);  // one batch's loss: noisy; it starts near 1
}
