// Tape overhead on the shapes the learners train: a Gaussian-NLL step of the MLP 11→256→256→(2, 2)
// (forward + backward, no optimiser) at several batch sizes. Items = samples.
// Run: build-<dir>/tests/modules/autodiff/autodiff_tape_bench
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>
import mimic.core;
import mimic.tensor;
import mimic.autodiff;

namespace {

namespace ad = mimic::autodiff;
using ad::Shape;
using ad::Var;

struct Net {
  std::vector<float> w1, b1, w2, b2, wm, bm, ws, bs, g;  // g: one gradient slab for all of them
  explicit Net(mimic::core::Rng& rng) {
    auto init = [&rng](std::vector<float>& v, std::size_t n, float bound) {
      v.resize(n);
      for (auto& x : v) x = bound * (2 * rng.uniform_float() - 1);
    };
    init(w1, 256 * 11, 0.3f);
    init(b1, 256, 0.3f);
    init(w2, 256 * 256, 0.06f);
    init(b2, 256, 0.06f);
    init(wm, 2 * 256, 0.06f);
    init(bm, 2, 0.06f);
    init(ws, 2 * 256, 0.06f);
    init(bs, 2, 0.06f);
    g.assign(w1.size() + b1.size() + w2.size() + b2.size() + wm.size() + bm.size() + ws.size() + bs.size(), 0.f);
  }
};

void bm_gaussian_step(benchmark::State& state) {
  const std::int64_t batch = state.range(0);
  mimic::core::Rng rng(1);
  Net net(rng);
  std::vector<float> obs(std::size_t(batch) * 11), act(std::size_t(batch) * 2);
  for (auto& x : obs) x = rng.uniform_float();
  for (auto& x : act) x = rng.uniform_float();
  ad::Tape tape;
  for (auto _ : state) {
    tape.rewind();
    float* g = net.g.data();
    auto p = [&](std::vector<float>& v, Shape s) {
      const Var r = tape.param({v.data(), s}, {g, s});
      g += s.numel();
      return r;
    };
    const Var w1 = p(net.w1, Shape{256, 11}), b1 = p(net.b1, Shape{256}), w2 = p(net.w2, Shape{256, 256}),
              b2 = p(net.b2, Shape{256}), wm = p(net.wm, Shape{2, 256}), bm = p(net.bm, Shape{2}),
              ws = p(net.ws, Shape{2, 256}), bs = p(net.bs, Shape{2});
    const Var x = tape.input({obs.data(), Shape{batch, 11}});
    const Var h = tape.relu(tape.linear(tape.relu(tape.linear(x, w1, b1)), w2, b2));
    const Var mu = tape.linear(h, wm, bm);
    const Var log_std = tape.clamp(tape.linear(h, ws, bs), -20.f, 2.f);
    const Var nll =
        tape.neg(tape.mean_all(tape.gaussian_log_prob(tape.input({act.data(), Shape{batch, 2}}), mu, log_std)));
    tape.backward(nll);
    benchmark::DoNotOptimize(net.g.data());
  }
  state.SetItemsProcessed(state.iterations() * batch);
}

BENCHMARK(bm_gaussian_step)->Arg(32)->Arg(256)->Arg(1024);

}  // namespace

BENCHMARK_MAIN();
