// Golden check of the 571 REINFORCE loop (docs/algorithms.md §7): five iterations of mimic's
// train_reinforce on inverted-pendulum-v4 (100 trajectories of <= 200 steps, returns-to-go,
// population-std normalisation, 5 epochs of N // 64 baseline minibatches, the updated baseline,
// one Adam step on −mean(log π·(G − b))) must end on the weights PyTorch reaches when it replays
// the same iterations from the same initial weights on the same batches and minibatch orders.
// pg571_torch_replay.npz (PROVENANCE.md; bench/peers/gen_pg571_torch_replay.py, which drives
// test_pg_dump.cpp) holds PyTorch's final weights and the recorded trajectory lengths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "../common/learner_fixture.h"
import mimic.core;
import mimic.checkpoint;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.nn;
import mimic.policies;
import mimic.learners.reinforce;

using namespace mimic;
namespace ck = mimic::checkpoint;
namespace R = mimic::learners::reinforce;

namespace {

struct Trained {
  std::unique_ptr<policies::Policy> policy, baseline;
  std::vector<int> lengths;  // (iterations x 100) trajectory lengths
};

// The setup test_pg_dump.cpp records (seeds 11, 12, 7, 3); `baseline_epochs` lets the test show
// that a wrong loop is detected.
Trained train(int baseline_epochs) {
  auto env = std::move(envs::registry::make_env("inverted-pendulum-v4").value());
  auto pair = fixture::rl_pair(4, 1, 64, 11, 12);  // RLPolicy mlp(4, 64, 2, 2) and RLBaseline mlp(4, 64, 1, 2)
  Trained r{std::move(pair.policy), std::move(pair.baseline), {}};
  R::ReinforceOptions o;
  o.num_iters = 5;
  o.baseline_epochs = baseline_epochs;
  o.seed = 7;
  o.log_every = 0;
  core::Rng order(3);
  auto res = R::train_reinforce(*r.policy, *r.baseline, *env, o, order, nullptr,
                                [&](int, double mean_return, int, double) -> core::Expected<void> {
                                  r.lengths.push_back(static_cast<int>(std::lround(mean_return * 100)));
                                  return {};
                                });
  EXPECT_TRUE(res.has_value());
  return r;
}

// Largest |mimic − PyTorch| over every parameter of `net` ("policy" or "baseline").
double max_diff(const policies::Policy& p, const std::vector<ck::NamedTensor>& ref, const std::string& net) {
  double worst = 0.0;
  for (const auto& info : p.params().infos()) {
    const auto* t = ck::find_tensor(ref, net + "." + info.name);
    core::check(t != nullptr, "pg571_torch_replay.npz lacks " + net + "." + info.name);
    const auto want = t->f32();
    core::check(want.size() == info.size, "pg571_torch_replay.npz: size of " + net + "." + info.name);
    const auto got = p.params().values().subspan(info.offset, info.size);
    for (std::size_t i = 0; i < info.size; ++i) worst = std::max(worst, std::abs(double(got[i]) - double(want[i])));
  }
  return worst;
}

}  // namespace

TEST(ReinforceGolden, FiveIterationsOnThePendulumEndOnPyTorchsWeights) {
  auto ref = ck::read_npz(std::string(MIMIC_TESTDATA) + "/course/pg571_torch_replay.npz");
  ASSERT_TRUE(ref.has_value()) << ref.error().describe();
  const Trained r = train(5);
  // The batches are mimic's own rollouts: the same total steps per iteration as when the file was
  // made (a change of the env, the rollout or the Rng streams means regenerating it).
  const auto lengths = ck::find_tensor(*ref, "lengths")->to_f64();  // (5 x 100)
  ASSERT_EQ(r.lengths.size(), 5u);
  for (int it = 0; it < 5; ++it) {
    double steps = 0;
    for (int k = 0; k < 100; ++k) steps += lengths[it * 100 + k];
    EXPECT_EQ(r.lengths[it], static_cast<int>(steps)) << "iteration " << it;
  }
  // float32 rounding only: the weights moved by ~5e-3 (policy) and ~0.3 (baseline).
  EXPECT_LT(max_diff(*r.policy, *ref, "policy"), 2e-6);
  EXPECT_LT(max_diff(*r.baseline, *ref, "baseline"), 2e-6);
  // One baseline epoch fewer per iteration is visibly another loop.
  const Trained wrong = train(4);
  EXPECT_GT(max_diff(*wrong.baseline, *ref, "baseline"), 1e-3);
  EXPECT_GT(max_diff(*wrong.policy, *ref, "policy"), 1e-5);
}
