// GEMM throughput on the shapes the MLP 11→256→256→2 uses, against Eigen's GEMM for reference.
// Run: build-<dir>/tests/modules/tensor/tensor_gemm_bench
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <vector>
import mimic.core;
import mimic.tensor;

namespace {

using mimic::tensor::Trans;
using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Shape {
  int m, n, k;
  Trans ta, tb;
};

Shape shape_of(const benchmark::State& state) {
  return {int(state.range(0)), int(state.range(1)), int(state.range(2)), Trans(state.range(3)), Trans(state.range(4))};
}

void fill(std::vector<float>& v, mimic::core::Rng& rng) {
  for (auto& x : v) x = rng.uniform_float() - 0.5f;
}

void bm_gemm(benchmark::State& state) {
  const Shape s = shape_of(state);
  mimic::core::Rng rng(1);
  std::vector<float> a(std::size_t(s.m) * s.k), b(std::size_t(s.k) * s.n), c(std::size_t(s.m) * s.n);
  fill(a, rng);
  fill(b, rng);
  const int lda = s.ta == Trans::no ? s.k : s.m, ldb = s.tb == Trans::no ? s.n : s.k;
  for (auto _ : state) {
    mimic::tensor::gemm(s.ta, s.tb, s.m, s.n, s.k, 1.0f, a.data(), lda, b.data(), ldb, 0.0f, c.data(), s.n);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOPs"] =
      benchmark::Counter(2.0 * s.m * s.n * s.k * double(state.iterations()) / 1e9, benchmark::Counter::kIsRate);
}

void bm_eigen(benchmark::State& state) {
  const Shape s = shape_of(state);
  mimic::core::Rng rng(1);
  RowMat a = s.ta == Trans::no ? RowMat(s.m, s.k) : RowMat(s.k, s.m);
  RowMat b = s.tb == Trans::no ? RowMat(s.k, s.n) : RowMat(s.n, s.k);
  a.setRandom();
  b.setRandom();
  RowMat c(s.m, s.n);
  for (auto _ : state) {
    if (s.ta == Trans::no && s.tb == Trans::no) c.noalias() = a * b;
    if (s.ta == Trans::no && s.tb == Trans::yes) c.noalias() = a * b.transpose();
    if (s.ta == Trans::yes && s.tb == Trans::no) c.noalias() = a.transpose() * b;
    if (s.ta == Trans::yes && s.tb == Trans::yes) c.noalias() = a.transpose() * b.transpose();
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOPs"] =
      benchmark::Counter(2.0 * s.m * s.n * s.k * double(state.iterations()) / 1e9, benchmark::Counter::kIsRate);
}

void mlp_shapes(benchmark::internal::Benchmark* b) {
  const long no = 0, yes = 1;
  for (long batch : {1, 32, 256, 1024}) {
    b->Args({batch, 256, 11, no, yes});   // layer 1 forward X·Wᵀ
    b->Args({batch, 256, 256, no, yes});  // layer 2 forward
    b->Args({batch, 2, 256, no, yes});    // layer 3 forward
    if (batch == 1) {
      b->Args({batch, 256, 11, no, no});  // the same products on pre-transposed weights (in x out)
      b->Args({batch, 256, 256, no, no});
      continue;
    }
    b->Args({256, 256, batch, yes, no});  // dW2 = dYᵀ·X
    b->Args({256, 11, batch, yes, no});   // dW1
    b->Args({2, 256, batch, yes, no});    // dW3
    b->Args({batch, 256, 256, no, no});   // dX2 = dY·W
    b->Args({batch, 256, 2, no, no});     // dX3
  }
  b->ArgNames({"m", "n", "k", "ta", "tb"});
}

// Square products (matmul/<n> in nn_bench) in the four transpose forms.
void square_shapes(benchmark::internal::Benchmark* b) {
  for (long n : {64, 256, 1024})
    for (long ta : {0, 1})
      for (long tb : {0, 1}) b->Args({n, n, n, ta, tb});
  b->ArgNames({"m", "n", "k", "ta", "tb"});
}

BENCHMARK(bm_gemm)->Apply(mlp_shapes);
BENCHMARK(bm_eigen)->Apply(mlp_shapes);
BENCHMARK(bm_gemm)->Apply(square_shapes);
BENCHMARK(bm_eigen)->Apply(square_shapes);

}  // namespace

BENCHMARK_MAIN();
