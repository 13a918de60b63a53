// Determinism (two processes, bitwise) and allocation-free steady state of the training paths.
#include <gtest/gtest.h>

#include <unistd.h>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <span>
#include <string>
#include <vector>
import mimic.core;
import mimic.tensor;
import mimic.autodiff;
import mimic.nn;
import mimic.optim;
import mimic.dist;

// ---- a counting global allocator (this executable only) ----
namespace {
std::atomic<long> g_allocations{0};
void* counted(std::size_t n, std::size_t align = 0) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (n == 0) n = 1;
  void* p = align ? std::aligned_alloc(align, (n + align - 1) / align * align) : std::malloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace
void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void* operator new(std::size_t n, std::align_val_t a) { return counted(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted(n, static_cast<std::size_t>(a)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return std::malloc(n ? n : 1); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return std::malloc(n ? n : 1); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace {

using mimic::tensor::Shape;
using mimic::tensor::View;

constexpr int kObs = 11, kAct = 2, kData = 2000;

// A learner-shaped fixture: dataset, MLP 11→256→256→out, workspace, Adam, a minibatch buffer.
struct Trainer {
  mimic::nn::ParamSet params;
  mimic::nn::Mlp mlp;
  std::vector<float> data_x, data_y, xb, yb, dy;
  mimic::core::Rng rng;
  int batch;
  mimic::nn::MlpWorkspace ws;
  mimic::optim::Optimizer opt;
  mimic::autodiff::Tape tape;

  Trainer(std::uint64_t seed, int out, int b, const mimic::optim::OptimizerConfig& cfg)
      : mlp(mimic::nn::add_mlp(params, "trunk", {.in = kObs, .hidden = 256, .out = out, .depth = 2})),
        rng(seed),
        batch(b),
        ws(mlp, b),
        opt(params, cfg) {
    mimic::nn::init_mlp(params, mlp, rng);
    data_x.resize(size_t(kData) * kObs);
    data_y.resize(size_t(kData) * kAct);
    rng.fill_normal(data_x);
    // A learnable target: y = tanh of two fixed projections of x.
    for (int i = 0; i < kData; ++i)
      for (int a = 0; a < kAct; ++a) {
        float s = 0;
        for (int j = 0; j < kObs; ++j) s += data_x[i * kObs + j] * float((j + a) % 3 - 1);
        data_y[i * kAct + a] = std::tanh(0.3f * s);
      }
    xb.resize(size_t(b) * kObs);
    yb.resize(size_t(b) * kAct);
    dy.resize(size_t(b) * out);
  }
  void gather() {
    for (int r = 0; r < batch; ++r) {
      const auto i = static_cast<size_t>(rng.below(kData));
      for (int j = 0; j < kObs; ++j) xb[r * kObs + j] = data_x[i * kObs + j];
      for (int j = 0; j < kAct; ++j) yb[r * kAct + j] = data_y[i * kAct + j];
    }
  }
  // Fused MLP + MSE + optimiser: the BC hot loop.
  float mse_step() {
    gather();
    params.zero_grad();
    const auto fr = mimic::nn::mlp_forward(mlp, params, xb, batch, ws);
    const float loss = mimic::nn::mse_forward_backward(dy.data(), fr.output.data(), yb.data(), batch * kAct);
    mimic::nn::mlp_backward(mlp, params, xb, dy, batch, ws);
    opt.step(params);
    return loss;
  }
  // Tape-based Gaussian NLL + optimiser (the 579 PolicyGaussian loss).
  float tape_gaussian_step() {
    gather();
    params.zero_grad();
    tape.rewind();
    auto out = mimic::nn::mlp(tape, params, mlp, tape.input(View<const float>(xb.data(), Shape{batch, kObs})));
    auto loss = mimic::dist::gaussian_nll(tape, out, tape.input(View<const float>(yb.data(), Shape{batch, kAct})), {});
    tape.backward(loss);
    opt.step(params);
    return tape.item(loss);
  }
};

// `steps` Adam steps from `seed`; returns the hash of the ParamSet (and the optimiser moments).
std::uint64_t train_hash(std::uint64_t seed, int batch = 64, int steps = 200) {
  Trainer t(seed, kAct, batch, mimic::optim::adam(1e-3));
  float first = 0, last = 0;
  for (int s = 0; s < steps; ++s) {
    const float l = t.mse_step();
    if (s == 0) first = l;
    last = l;
  }
  EXPECT_LT(last, first);  // it learns, so the hash covers a real trajectory
  mimic::core::Hasher h;
  h.update(std::span<const float>(t.params.values()));
  for (const auto& s : t.opt.state()) h.update(std::span<const float>(s.values));
  return h.digest() ^ t.params.hash();
}

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  buf[n] = 0;
  return buf;
}

// Runs this executable again as a child (see ChildMode) and returns the hash it prints.
std::string child_hash(std::uint64_t seed) {
  const std::string cmd = "MIMIC_NN_DETERMINISM_CHILD=" + std::to_string(seed) + " '" + self_exe() + "' 2>&1";
  FILE* f = popen(cmd.c_str(), "r");
  if (!f) return {};
  std::string out;
  char line[512];
  while (fgets(line, sizeof line, f)) out += line;
  pclose(f);
  const auto at = out.find("MIMIC_HASH=");
  return at == std::string::npos ? "no hash in: " + out : out.substr(at + 11, 16);
}

std::string hex(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

// With MIMIC_NN_DETERMINISM_CHILD=<seed> set, the executable trains, prints the hash and exits
// before any test runs (a global environment's SetUp runs after GoogleTest's initialisation).
class ChildMode : public ::testing::Environment {
 public:
  void SetUp() override {
    const char* seed = std::getenv("MIMIC_NN_DETERMINISM_CHILD");
    if (seed == nullptr) return;
    std::printf("MIMIC_HASH=%s\n", hex(train_hash(std::strtoull(seed, nullptr, 10))).c_str());
    std::fflush(stdout);
    std::_Exit(0);
  }
};
const auto* const kChildMode = ::testing::AddGlobalTestEnvironment(new ChildMode);

TEST(Determinism, TwoProcessesSameParamSetHash) {
  ASSERT_FALSE(self_exe().empty());
  const std::string here = hex(train_hash(7));
  const std::string a = child_hash(7), b = child_hash(7);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, here);
  // A different seed must change the hash, or the test could not fail.
  EXPECT_NE(child_hash(8), a);
}

// --threads N splits every GEMM into disjoint output blocks and never splits k, so a training run
// is the same bits for any N. Batch 256 puts the 256 x 256 layers' GEMMs above the threading cutoff.
TEST(Determinism, AnyThreadCountSameParamSetHash) {
  std::vector<std::string> hashes;
  for (int t : {1, 2, 3}) {
    mimic::core::set_threads(t);
    hashes.push_back(hex(train_hash(7, 256, 20)));
  }
  mimic::core::set_threads(1);
  EXPECT_EQ(hashes[1], hashes[0]);
  EXPECT_EQ(hashes[2], hashes[0]);
  EXPECT_NE(hex(train_hash(8, 256, 20)), hashes[0]);  // the hash sees the trajectory
}

// ---- allocation counting: warm up once, then the 2nd and 3rd iterations must not allocate ----
template <class F>
long allocations_in_steps_2_and_3(F&& step) {
  step();
  const long before = g_allocations.load();
  step();
  step();
  return g_allocations.load() - before;
}

TEST(Allocation, CounterSeesAllocations) {
  const long before = g_allocations.load();
  auto* v = new std::vector<float>(100);
  delete v;
  EXPECT_GE(g_allocations.load() - before, 2);
}

TEST(Allocation, FusedMlpTrainStep) {
  Trainer t(1, kAct, 64, mimic::optim::adam(1e-3));
  EXPECT_EQ(allocations_in_steps_2_and_3([&] { t.mse_step(); }), 0);
}

TEST(Allocation, TapeGaussianNllTrainStep) {
  Trainer t(2, 2 * kAct, 32, mimic::optim::adam(1e-4));
  EXPECT_EQ(allocations_in_steps_2_and_3([&] { t.tape_gaussian_step(); }), 0);
}

TEST(Allocation, AdamAdamWEmaUpdates) {
  Trainer t(3, kAct, 8, mimic::optim::adamw(1e-3, 1e-6));
  mimic::optim::Optimizer adam(t.params, mimic::optim::adam(1e-3));
  mimic::optim::Ema ema(t.params, {});
  mimic::optim::EmaConfig dp;
  dp.rule = mimic::optim::EmaRule::dp_reference;
  mimic::optim::Ema ema_dp(t.params, dp);
  for (float& g : t.params.grads()) g = 0.01f;
  EXPECT_EQ(allocations_in_steps_2_and_3([&] {
              t.opt.step(t.params);
              adam.step(t.params, 1e-3);
              ema.step(t.params);
              ema_dp.step(t.params);
              mimic::optim::clip_grad_norm(t.params, 1.0f);
            }),
            0);
}

TEST(Allocation, NoGradInference) {
  Trainer t(4, kAct, 16, mimic::optim::adam(1e-3));
  std::vector<float> y(16 * kAct);
  EXPECT_EQ(allocations_in_steps_2_and_3([&] {
              mimic::nn::mlp_infer(t.mlp, t.params, std::span<const float>(t.data_x.data(), kObs),
                                   std::span<float>(y.data(), kAct), 1, t.ws);
              mimic::nn::mlp_infer(t.mlp, t.params, std::span<const float>(t.data_x.data(), 16 * kObs), y, 16, t.ws);
            }),
            0);
}

}  // namespace
