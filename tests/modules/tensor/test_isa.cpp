// Every GEMM kernel variant this CPU runs (tensor-isa.cpp), against a float64 (float) or long
// double (double) reference with a rounding bound, and against each other bit for bit. Variants the
// CPU cannot run are listed as skipped, so a log shows which ones were not executed here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <tuple>
#include <vector>
import mimic.core;
import mimic.tensor;

namespace {

using mimic::tensor::Trans;

struct Case {
  Trans ta, tb;
  int m, n, k;
};

template <class T>
struct Operands {
  int lda, ldb, ldc;
  std::vector<T> a, b, c0, bias;
};

template <class T>
Operands<T> make(const Case& s, int pad) {
  mimic::core::Rng rng(99 + s.m * 7 + s.n * 13 + s.k * 17);
  Operands<T> o;
  const int a_rows = s.ta == Trans::no ? s.m : s.k, a_cols = s.ta == Trans::no ? s.k : s.m;
  const int b_rows = s.tb == Trans::no ? s.k : s.n, b_cols = s.tb == Trans::no ? s.n : s.k;
  o.lda = a_cols + pad;
  o.ldb = b_cols + pad;
  o.ldc = s.n + pad;
  auto fill = [&](std::vector<T>& v, std::size_t n) {
    v.resize(n);
    for (auto& x : v) x = static_cast<T>(rng.uniform(-1.0, 1.0));
  };
  fill(o.a, std::size_t(a_rows) * o.lda);
  fill(o.b, std::size_t(b_rows) * o.ldb);
  fill(o.c0, std::size_t(s.m) * o.ldc);
  fill(o.bias, std::size_t(s.n));
  return o;
}

template <class T>
using Wide = std::conditional_t<std::is_same_v<T, float>, double, long double>;

// |got − exact| ≤ (k + 3)·u·(Σ|a·b| + |beta·c| + |bias|): the FMA chain's error bound, u the unit roundoff.
template <class T>
void expect_close(const Case& s, const Operands<T>& o, const std::vector<T>& got, T alpha, T beta, bool bias,
                  bool relu) {
  using W = Wide<T>;
  const W u = W(std::numeric_limits<T>::epsilon()) / 2;
  for (int i = 0; i < s.m; ++i)
    for (int j = 0; j < s.n; ++j) {
      W sum = 0, mag = 0;
      for (int p = 0; p < s.k; ++p) {
        const W av = s.ta == Trans::no ? o.a[std::size_t(i) * o.lda + p] : o.a[std::size_t(p) * o.lda + i];
        const W bv = s.tb == Trans::no ? o.b[std::size_t(p) * o.ldb + j] : o.b[std::size_t(j) * o.ldb + p];
        sum += av * bv;
        mag += std::fabs(av * bv);
      }
      const W cv = o.c0[std::size_t(i) * o.ldc + j];
      W exact = W(alpha) * sum + W(beta) * cv + (bias ? W(o.bias[j]) : W(0));
      mag = std::fabs(W(alpha)) * mag + std::fabs(W(beta) * cv) + (bias ? std::fabs(W(o.bias[j])) : W(0));
      if (relu && exact < 0) exact = 0;
      const W tol = (s.k + 3) * u * mag + std::numeric_limits<T>::min();
      const W g = got[std::size_t(i) * o.ldc + j];
      ASSERT_LE(std::fabs(g - exact), tol) << "ta=" << int(s.ta) << " tb=" << int(s.tb) << " m=" << s.m << " n=" << s.n
                                           << " k=" << s.k << " at (" << i << ", " << j << ")";
    }
}

// Packed-path shapes (m and k ≥ 128, n ≥ 16) with ragged edges around the tiles (6/12 x 16/32), the
// k slice (256) and the row block, plus small ones that take the unpacked paths.
const Case kCases[] = {
    {Trans::no, Trans::no, 16, 16, 16},     {Trans::no, Trans::yes, 32, 256, 256},
    {Trans::yes, Trans::no, 256, 256, 64},  {Trans::no, Trans::no, 164, 256, 256},
    {Trans::yes, Trans::yes, 137, 45, 300}, {Trans::no, Trans::yes, 200, 33, 513},
    {Trans::yes, Trans::no, 129, 270, 40},  {Trans::no, Trans::no, 300, 70, 257},
    {Trans::no, Trans::yes, 1, 256, 256},   {Trans::no, Trans::no, 7, 9, 30},
    {Trans::yes, Trans::yes, 130, 17, 17},  {Trans::no, Trans::no, 600, 40, 20},
};

template <class T>
std::vector<T> run(const Case& s, const Operands<T>& o, T alpha, T beta) {
  std::vector<T> c = o.c0;
  mimic::tensor::gemm(s.ta, s.tb, s.m, s.n, s.k, alpha, o.a.data(), o.lda, o.b.data(), o.ldb, beta, c.data(), o.ldc);
  return c;
}

class Variants : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    previous_ = mimic::tensor::kernel_variant();
    bool runs = false;
    for (const char* v : mimic::tensor::kernel_variants()) runs = runs || GetParam() == v;
    if (!runs) GTEST_SKIP() << "this CPU does not run the " << GetParam() << " kernels";
    ASSERT_TRUE(mimic::tensor::select_kernel_variant(GetParam()));
  }
  void TearDown() override { mimic::tensor::select_kernel_variant(previous_); }
  std::string previous_;
};

TEST_P(Variants, FloatMatchesTheFloat64Reference) {
  for (const Case& s : kCases) {
    const auto o = make<float>(s, 3);
    expect_close<float>(s, o, run<float>(s, o, 1.0f, 0.0f), 1.0f, 0.0f, false, false);
    expect_close<float>(s, o, run<float>(s, o, -0.5f, 0.75f), -0.5f, 0.75f, false, false);
  }
}

TEST_P(Variants, DoubleMatchesTheLongDoubleReference) {
  for (const Case& s : kCases) {
    const auto o = make<double>(s, 1);
    expect_close<double>(s, o, run<double>(s, o, 1.0, 0.0), 1.0, 0.0, false, false);
    expect_close<double>(s, o, run<double>(s, o, 2.0, 1.0), 2.0, 1.0, false, false);
  }
}

TEST_P(Variants, FusedBiasAndReluMatchTheReference) {
  for (const Case& s : kCases) {
    const auto o = make<float>(s, 2);
    for (const bool relu : {false, true}) {
      std::vector<float> c = o.c0;
      mimic::tensor::gemm_fused(s.ta, s.tb, s.m, s.n, s.k, 1.0f, o.a.data(), o.lda, o.b.data(), o.ldb, 0.5f, c.data(),
                                o.ldc, o.bias.data(), relu);
      expect_close<float>(s, o, c, 1.0f, 0.5f, true, relu);
    }
  }
}

// Variants differ in speed only: the same bits as the first variant the CPU runs. (The generic
// variant fuses multiply-adds only when the baseline ISA has FMA, as x86-64-v3 does.)
TEST_P(Variants, GiveTheSameBitsAsEveryOtherVariant) {
  const auto all = mimic::tensor::kernel_variants();
#if defined(__FMA__)
  const char* first = all.front();
#else
  if (GetParam() == "generic" || all.size() < 2) GTEST_SKIP() << "the generic variant has no FMA in this baseline";
  const char* first = all[1];
#endif
  for (const Case& s : kCases) {
    const auto o = make<float>(s, 0);
    const auto mine = run<float>(s, o, 1.0f, 0.5f);
    ASSERT_TRUE(mimic::tensor::select_kernel_variant(first));
    const auto theirs = run<float>(s, o, 1.0f, 0.5f);
    ASSERT_TRUE(mimic::tensor::select_kernel_variant(GetParam()));
    ASSERT_EQ(mine, theirs) << GetParam() << " vs " << first << ": m=" << s.m << " n=" << s.n << " k=" << s.k;
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, Variants, ::testing::Values("generic", "avx2", "avx512"),
                         [](const auto& info) { return info.param; });

// Threads split C into disjoint blocks and never split k: N = 1, 2, 3 give the same bits.
TEST(GemmThreads, AnyThreadCountGivesTheSameBits) {
  const Case shapes[] = {{Trans::no, Trans::yes, 1024, 256, 256},
                         {Trans::yes, Trans::no, 256, 256, 1024},
                         {Trans::no, Trans::no, 300, 500, 300},
                         {Trans::no, Trans::no, 137, 1030, 260}};
  for (const Case& s : shapes) {
    const auto o = make<float>(s, 1);
    mimic::core::set_threads(1);
    const auto one = run<float>(s, o, 1.0f, 0.5f);
    for (int t : {2, 3}) {
      mimic::core::set_threads(t);
      ASSERT_EQ(run<float>(s, o, 1.0f, 0.5f), one) << t << " threads: m=" << s.m << " n=" << s.n << " k=" << s.k;
    }
  }
  mimic::core::set_threads(1);
}

TEST(Variants, UnknownNameIsRejectedAndChangesNothing) {
  const std::string before = mimic::tensor::kernel_variant();
  EXPECT_FALSE(mimic::tensor::select_kernel_variant("sse9"));
  EXPECT_EQ(before, mimic::tensor::kernel_variant());
}

}  // namespace
