// mimic.learners.resume's envelope, which BC/DAgger/REINFORCE and diffusion snapshots share: a
// network's training state round-trips bitwise, exact_text doubles read back exactly, load() reads
// what write_snapshot sealed, and missing or ill-sized entries are mismatch errors naming them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <system_error>
#include <vector>
import mimic.core;
import mimic.checkpoint;
import mimic.optim;
import mimic.learners.resume;

namespace resume = mimic::learners::resume;
namespace ck = mimic::checkpoint;
namespace optim = mimic::optim;
using mimic::core::ErrorCode;
using mimic::core::Rng;

namespace {

// An AdamW after a few steps on a 5-float slab, so its moments and t are not the initial ones.
struct Trained {
  std::vector<float> values = {0.5f, -1.25f, 2.0f, 0.125f, -0.75f};
  optim::Optimizer opt{5, optim::adamw(1e-2)};
  Trained() {
    const std::vector<float> grads = {0.3f, -0.1f, 0.7f, 0.01f, -0.4f};
    for (int i = 0; i < 3; ++i) opt.step(values, grads, 1e-2);
  }
};

std::vector<float> copy(std::span<const float> s) { return {s.begin(), s.end()}; }

}  // namespace

TEST(ResumeEnvelope, NetworkStateRoundTripsBitwise) {
  Trained t;
  const std::vector<std::int64_t> perm = {3, 0, 4, 1, 2};
  ck::Checkpoint c;
  resume::put_net(c, "policy", t.values, t.opt, 17, perm, 2);
  std::vector<float> values(5, 0.0f);
  optim::Optimizer fresh(5, optim::adamw(1e-2));
  auto got = resume::get_net(c, "policy", values, fresh);
  ASSERT_TRUE(got) << got.error().describe();
  EXPECT_EQ(values, t.values);
  EXPECT_EQ(fresh.step_count(), 3);
  const auto a = t.opt.state(), b = fresh.state();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(copy(a[k].values), copy(b[k].values)) << a[k].name;
  EXPECT_EQ(got->steps, 17);
  EXPECT_EQ(got->permutation, perm);
  EXPECT_EQ(got->position, 2);
  // Another net name is not there; another slab size is another architecture.
  auto other = resume::get_net(c, "baseline", values, fresh);
  ASSERT_FALSE(other);
  EXPECT_EQ(other.error().code, ErrorCode::mismatch);
  EXPECT_NE(other.error().describe().find("'baseline.values'"), std::string::npos) << other.error().describe();
  std::vector<float> wider(6, 0.0f);
  optim::Optimizer wide(6, optim::adamw(1e-2));
  auto bad = resume::get_net(c, "policy", wider, wide);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().describe().find("has 5 values, the run has 6"), std::string::npos) << bad.error().describe();
}

TEST(ResumeEnvelope, SealedSnapshotLoadsWithItsPayload) {
  const auto dir = std::filesystem::temp_directory_path() / ("mimic-resume-envelope-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = resume::path_in(dir.string());
  EXPECT_EQ(path, dir.string() + "/resume.ckpt");
  Rng order(42);
  (void)order.uniform();
  ck::Checkpoint c;
  const double loss = 0.1 + 0.2;  // not a short decimal
  c.metadata["loop.loss"] = resume::exact_text(loss);
  c.optimizer.counters["loop.n"] = 9;
  const std::vector<std::string> command = {"train", "--env", "reacher-v4", "--set", "a=b c"};
  ASSERT_TRUE(resume::write_snapshot(path, c, 12, command, order));
  auto s = resume::load(path);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  ASSERT_TRUE(s) << s.error().describe();
  EXPECT_EQ(s->progress.next, 12);
  EXPECT_EQ(s->progress.command, command);
  EXPECT_EQ(Rng::from_state(s->ckpt.rng_states.at("order")).uniform(), order.uniform());
  auto back = resume::read_exact(s->ckpt, "loop.loss");
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, loss);  // bitwise
  auto n = resume::read_counter(s->ckpt, "loop.n");
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 9);
  auto missing = resume::read_counter(s->ckpt, "loop.m");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::mismatch);
  EXPECT_NE(missing.error().describe().find("'loop.m'"), std::string::npos);
  EXPECT_FALSE(resume::read_exact(s->ckpt, "loop.none"));
}
