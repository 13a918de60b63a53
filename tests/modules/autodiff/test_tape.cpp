// Tape mechanics: arena reuse without allocation, stale handles, gradient accumulation into
// external buffers, float32/float64 agreement and the NaN detector.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>
import mimic.tensor;
import mimic.autodiff;

// Counting global allocator: the tests below read the count around a warmed-up step.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

namespace ad = mimic::autodiff;
using ad::Shape;
using ad::Var;

template <class T>
std::vector<T> values(std::size_t n, std::uint64_t seed, double scale = 1.0) {
  std::vector<T> v(n);
  std::uint64_t s = seed + 99;
  for (auto& x : v) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    x = T(scale * (double(s >> 11) / 9007199254740992.0 * 2 - 1));
  }
  return v;
}

// A Gaussian-NLL MLP step (11 → 32 → 32 → mean 2, log-std 2 heads) plus a conv/group_norm/mish
// block: the graph shapes the nn engineer's train steps and the diffusion U-Net use.
template <class T>
struct Model {
  std::vector<T> w1 = values<T>(32 * 11, 1, 0.3), b1 = values<T>(32, 2, 0.1), w2 = values<T>(32 * 32, 3, 0.2),
                 b2 = values<T>(32, 4, 0.1), wm = values<T>(2 * 32, 5, 0.2), ws = values<T>(2 * 32, 6, 0.2),
                 cw = values<T>(4 * 2 * 5, 7, 0.3), gamma = values<T>(4, 8, 1.0), beta = values<T>(4, 9, 0.1);
  std::vector<T> gw1 = std::vector<T>(w1.size()), gb1 = std::vector<T>(b1.size()), gw2 = std::vector<T>(w2.size()),
                 gb2 = std::vector<T>(b2.size()), gwm = std::vector<T>(wm.size()), gws = std::vector<T>(ws.size()),
                 gcw = std::vector<T>(cw.size()), ggamma = std::vector<T>(4), gbeta = std::vector<T>(4);
  std::vector<T> obs = values<T>(16 * 11, 10), act = values<T>(16 * 2, 11), seq = values<T>(16 * 2 * 8, 12);
  std::vector<std::int64_t> rows = {3, 1, 4, 1, 5, 9, 2, 6, 5, 3, 5, 8, 9, 7, 9, 3};

  std::vector<T*> grads() {
    return {gw1.data(), gb1.data(), gw2.data(),    gb2.data(),  gwm.data(),
            gws.data(), gcw.data(), ggamma.data(), gbeta.data()};
  }

  Var step(ad::TapeOf<T>& t) {
    t.rewind();
    auto p = [&t](std::vector<T>& v, std::vector<T>& g, Shape s) { return t.param({v.data(), s}, {g.data(), s}); };
    const Var W1 = p(w1, gw1, Shape{32, 11}), B1 = p(b1, gb1, Shape{32}), W2 = p(w2, gw2, Shape{32, 32}),
              B2 = p(b2, gb2, Shape{32}), WM = p(wm, gwm, Shape{2, 32}), WS = p(ws, gws, Shape{2, 32});
    const Var x = t.gather_rows(t.input({obs.data(), Shape{16, 11}}), rows);
    const Var h = t.relu(t.linear(t.relu(t.linear(x, W1, B1)), W2, B2));
    const Var mu = t.linear(h, WM, Var{});
    const Var log_std = t.clamp(t.linear(h, WS, Var{}), T(-5), T(2));
    const Var nll = t.neg(t.mean_all(t.gaussian_log_prob(t.input({act.data(), Shape{16, 2}}), mu, log_std)));
    const Var CW = p(cw, gcw, Shape{4, 2, 5}), G = p(gamma, ggamma, Shape{4}), Bt = p(beta, gbeta, Shape{4});
    const Var y = t.mish(t.group_norm(t.conv1d(t.input({seq.data(), Shape{16, 2, 8}}), CW, Var{}, 1, 2), 2, G, Bt));
    return t.add(nll, t.mul_scalar(t.mean_all(t.square(y)), T(0.1)));
  }
};

TEST(Tape, RepeatedGraphAllocatesNothingAfterWarmUp) {
  Model<float> m;
  ad::Tape tape;
  for (int warm = 0; warm < 2; ++warm) tape.backward(m.step(tape));
  const std::size_t capacity = tape.arena_capacity();
  const long before = g_allocations.load();
  for (int s = 0; s < 3; ++s) tape.backward(m.step(tape));
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(tape.arena_capacity(), capacity);
}

TEST(Tape, ParameterGradientsAccumulate) {
  Model<double> m;
  ad::TapeD tape;
  tape.backward(m.step(tape));
  const std::vector<double> once = m.gw1;
  tape.backward(m.step(tape));
  double norm = 0;
  for (std::size_t i = 0; i < once.size(); ++i) {
    EXPECT_NEAR(m.gw1[i], 2 * once[i], 1e-12);
    norm += once[i] * once[i];
  }
  EXPECT_GT(norm, 0.0);
}

TEST(Tape, FloatAndDoubleTapesAgree) {
  Model<float> mf;
  Model<double> md;
  ad::Tape tf;
  ad::TapeD td;
  const Var lf = mf.step(tf), ld = md.step(td);
  EXPECT_NEAR(tf.item(lf), td.item(ld), 1e-5 * (1 + std::abs(td.item(ld))));
  tf.backward(lf);
  td.backward(ld);
  const auto gf = mf.grads();
  const auto gd = md.grads();
  const std::size_t sizes[] = {
      mf.gw1.size(), mf.gb1.size(), mf.gw2.size(), mf.gb2.size(), mf.gwm.size(), mf.gws.size(), mf.gcw.size(), 4, 4};
  for (std::size_t p = 0; p < gf.size(); ++p) {
    double scale = 0;
    for (std::size_t i = 0; i < sizes[p]; ++i) scale = std::max(scale, std::abs(gd[p][i]));
    ASSERT_GT(scale, 0.0) << "parameter " << p << " got no gradient";
    for (std::size_t i = 0; i < sizes[p]; ++i) EXPECT_NEAR(gf[p][i], gd[p][i], 1e-4 * scale) << p << " " << i;
  }
}

TEST(Tape, ValuesOfASmallGraph) {
  ad::TapeD t;
  const std::vector<double> a = {1, 2, 3, 4}, b = {10, 20};
  const Var va = t.leaf({a.data(), Shape{2, 2}});
  const Var vb = t.input({b.data(), Shape{2}});
  const Var s = t.sum(t.mul(va, vb), 1);  // (1·10 + 2·20, 3·10 + 4·20)
  EXPECT_EQ(t.value(s)[0], 50.0);
  EXPECT_EQ(t.value(s)[1], 110.0);
  const Var loss = t.sum_all(s);
  t.backward(loss);
  EXPECT_EQ(t.item(loss), 160.0);
  const auto g = t.grad(va);
  EXPECT_EQ(g[0], 10.0);
  EXPECT_EQ(g[1], 20.0);
  EXPECT_EQ(g[2], 10.0);
  EXPECT_EQ(g[3], 20.0);
}

TEST(Tape, FiniteFlagCatchesNaN) {
  ad::Tape t;
  const std::vector<float> x = {-1.0f, 2.0f};
  const Var v = t.input({x.data(), Shape{2}});
  EXPECT_TRUE(t.finite(t.exp(v)));
  EXPECT_FALSE(t.finite(t.log(v)));  // log(−1) = NaN
}

TEST(TapeDeathTest, StaleVarAfterRewind) {
  ad::Tape t;
  const std::vector<float> x = {1.0f};
  const Var v = t.input({x.data(), Shape{1}});
  t.rewind();
  EXPECT_DEATH(t.value(v), "stale Var");
}

TEST(TapeDeathTest, BinaryShapeMismatchNamesBothShapes) {
  ad::Tape t;
  const std::vector<float> a(6), b(6);
  const Var va = t.input({a.data(), Shape{2, 3}}), vb = t.input({b.data(), Shape{3, 2}});
  EXPECT_DEATH(t.add(va, vb),
               "Tape::binary: operands do not broadcast over leading dims \\(a, b\\) \\(2, 3\\) vs \\(3, 2\\)");
}

TEST(TapeDeathTest, BackwardNeedsAScalar) {
  ad::Tape t;
  const std::vector<float> a(2);
  EXPECT_DEATH(t.backward(t.leaf({a.data(), Shape{2}})), "loss must have one element");
}

TEST(TapeDeathTest, SecondBackwardOnOneGraph) {
  ad::Tape t;
  const std::vector<float> a(1, 2.0f);
  const Var loss = t.square(t.leaf({a.data(), Shape{1}}));
  t.backward(loss);
  EXPECT_DEATH(t.backward(loss), "already run on this graph");
}

}  // namespace
