// Golden check of the 579 Gaussian BC step (docs/algorithms.md §3, §9): started from PyTorch's seed-0
// initialisation and fed the batches the handout's loop drew, mimic's GaussianPolicy + Adam 1e-4
// must print the handout's own epochs 0-9 (1.82484010, 1.75394077, ... 0.96061741) and follow
// PyTorch step by step. bc579_handout_trace.npz (PROVENANCE.md) holds the initial weights, the
// 70 batches of 32 rows and PyTorch's 70 step losses; the loss values below are the handout's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>
import mimic.core;
import mimic.checkpoint;
import mimic.optim;
import mimic.policies;
import mimic.learners.common;

using namespace mimic;
namespace ck = mimic::checkpoint;

namespace {
constexpr int kBatch = 32;
constexpr int kBatchesPerEpoch = 7;  // 250 // 32
// docs/algorithms.md §9, 579 BC Gaussian Reacher, epochs 0-9 as printed by the handout ('%.8f').
constexpr double kHandout[10] = {1.82484010, 1.75394077, 1.67324485, 1.58506186, 1.47073979,
                                 1.37155325, 1.31822487, 1.22702936, 1.06962404, 0.96061741};

std::vector<ck::NamedTensor> load(const std::string& file) {
  auto t = ck::read_npz(std::string(MIMIC_TESTDATA) + "/course/" + file);
  EXPECT_TRUE(t.has_value()) << (t ? "" : t.error().describe());
  return t ? std::move(*t) : std::vector<ck::NamedTensor>{};
}

const ck::NamedTensor& get(const std::vector<ck::NamedTensor>& ts, const char* name) {
  const auto* t = ck::find_tensor(ts, name);
  core::check(t != nullptr, std::string("missing tensor ") + name);
  return *t;
}

struct Replay {
  std::vector<double> step_losses;   // (70)
  std::vector<double> epoch_losses;  // (10) running_loss / num_batches
};

// Trains the handout's policy on the course data with the recorded batches. `perturb` shifts
// trunk.4.bias[2] (the first log-std output) so the test can show it detects a wrong step.
Replay replay(float perturb = 0.0f) {
  const auto data = load("reacher_expert_data.npz");
  const auto ref = load("bc579_handout_trace.npz");
  const auto obs = get(data, "observations").to_f64();  // (5 x 50 x 11)
  const auto act = get(data, "actions").f32();          // (5 x 50 x 2)
  const auto rows = get(ref, "batch_rows").i64();       // (70 x 32)

  policies::PolicySpec spec;  // mlp(11, 128, 4, 2), logσ clamped to [−5, 2], σ = e^logσ + 1e-8
  spec.kind = policies::PolicyKind::gaussian;
  spec.obs_dim = 11;
  spec.act_dim = 2;
  auto made = policies::make_policy(spec);
  core::check(made.has_value(), "make_policy");
  auto& policy = **made;
  auto& params = policy.params();
  for (const char* name :
       {"trunk.0.weight", "trunk.0.bias", "trunk.2.weight", "trunk.2.bias", "trunk.4.weight", "trunk.4.bias"}) {
    const auto id = params.find(name);
    core::check(id.has_value(), std::string("policy has no ") + name);
    const auto src = get(ref, name).f32();
    auto dst = params.values(*id);
    core::check(src.size() == dst.size(), std::string("size of ") + name);
    for (std::size_t i = 0; i < src.size(); ++i) dst[i] = src[i];
  }
  params.values(*params.find("trunk.4.bias"))[2] += perturb;

  learners::Trainer trainer(policy, optim::adam(1e-4));
  std::vector<float> o(kBatch * 11), a(kBatch * 2);
  Replay r;
  double running = 0.0;
  for (std::size_t b = 0; b * kBatch < rows.size(); ++b) {
    for (int i = 0; i < kBatch; ++i) {
      const auto row = static_cast<std::size_t>(rows[b * kBatch + i]);
      for (int j = 0; j < 11; ++j) o[i * 11 + j] = static_cast<float>(obs[row * 11 + j]);  // .float() of float64
      for (int j = 0; j < 2; ++j) a[i * 2 + j] = act[row * 2 + j];
    }
    auto loss = trainer.step(o, a, kBatch);
    core::check(loss.has_value(), "trainer.step");
    r.step_losses.push_back(*loss);
    running += *loss;
    if ((b + 1) % kBatchesPerEpoch == 0) {
      r.epoch_losses.push_back(running / kBatchesPerEpoch);
      running = 0.0;
    }
  }
  return r;
}
}  // namespace

TEST(BcHandoutTrace, ReproducesTheHandoutsPrintedEpochs) {
  const Replay r = replay();
  ASSERT_EQ(r.epoch_losses.size(), 10u);
  // PyTorch itself prints these to within 2e-7 (float32 summation order); mimic gets the same budget
  // plus a little: a wrong gradient, clamp or Adam detail moves them by 1e-3 or more within 10 epochs.
  for (int e = 0; e < 10; ++e) {
    std::printf("[%d] loss: %.8f   handout %.8f   diff %+.1e\n", e, r.epoch_losses[e], kHandout[e],
                r.epoch_losses[e] - kHandout[e]);
    EXPECT_NEAR(r.epoch_losses[e], kHandout[e], 2e-6) << "epoch " << e;
  }
}

TEST(BcHandoutTrace, FollowsPyTorchStepByStep) {
  const Replay r = replay();
  const auto ref = load("bc579_handout_trace.npz");
  const auto torch_losses = get(ref, "torch_step_losses").f64();
  ASSERT_EQ(r.step_losses.size(), torch_losses.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < torch_losses.size(); ++i)
    worst = std::fmax(worst, std::fabs(r.step_losses[i] - torch_losses[i]));
  std::printf("max |mimic - PyTorch| over the 70 step losses: %.2e\n", worst);
  EXPECT_LT(worst, 2e-6);
}

TEST(BcHandoutTrace, DetectsAPerturbedStart) {
  // The comparison can fail: a 1e-3 shift of one initial log-std bias is visible in the trace.
  const Replay r = replay(1e-3f);
  double worst = 0.0;
  for (int e = 0; e < 10; ++e) worst = std::fmax(worst, std::fabs(r.epoch_losses[e] - kHandout[e]));
  std::printf("perturbed start: max |epoch loss - handout| = %.2e\n", worst);
  EXPECT_GT(worst, 2e-5);
}
