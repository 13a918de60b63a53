#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <tuple>
#include <vector>
import mimic.core;
import mimic.tensor;

namespace {

using mimic::tensor::Trans;

template <class T>
std::vector<T> random_vector(std::size_t n, mimic::core::Rng& rng) {
  std::vector<T> v(n);
  for (auto& x : v) x = static_cast<T>(rng.uniform(-1.0, 1.0));
  return v;
}

// Runs gemm and gemm_naive on the same random operands (with padded leading dimensions) and
// compares every entry of C, including the padding, which must be left untouched.
template <class T>
void check_against_naive(Trans ta, Trans tb, int m, int n, int k, T alpha, T beta, int pad, double tol) {
  mimic::core::Rng rng(1234 + m * 7 + n * 13 + k * 17);
  const int a_rows = ta == Trans::no ? m : k, a_cols = ta == Trans::no ? k : m;
  const int b_rows = tb == Trans::no ? k : n, b_cols = tb == Trans::no ? n : k;
  const int lda = a_cols + pad, ldb = b_cols + pad, ldc = n + pad;
  auto a = random_vector<T>(std::size_t(a_rows) * lda + 1, rng);
  auto b = random_vector<T>(std::size_t(b_rows) * ldb + 1, rng);
  auto c0 = random_vector<T>(std::size_t(m) * ldc + 1, rng);
  auto c_fast = c0, c_ref = c0;
  if (beta == T(0)) {
    // beta == 0 must ignore C: poison the fast path's C with NaN.
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) c_fast[std::size_t(i) * ldc + j] = std::numeric_limits<T>::quiet_NaN();
  }
  mimic::tensor::gemm(ta, tb, m, n, k, alpha, a.data(), lda, b.data(), ldb, beta, c_fast.data(), ldc);
  mimic::tensor::gemm_naive(ta, tb, m, n, k, alpha, a.data(), lda, b.data(), ldb, beta, c_ref.data(), ldc);
  for (std::size_t i = 0; i < c_ref.size(); ++i) {
    const double scale = 1.0 + std::sqrt(double(k));
    ASSERT_NEAR(double(c_fast[i]), double(c_ref[i]), tol * scale)
        << "ta=" << int(ta) << " tb=" << int(tb) << " m=" << m << " n=" << n << " k=" << k << " at " << i;
  }
}

class GemmShapes : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(GemmShapes, FloatMatchesNaiveForAllTransposes) {
  const auto [m, n, k] = GetParam();
  for (Trans ta : {Trans::no, Trans::yes})
    for (Trans tb : {Trans::no, Trans::yes}) {
      check_against_naive<float>(ta, tb, m, n, k, 1.0f, 0.0f, 0, 1e-5);
      check_against_naive<float>(ta, tb, m, n, k, -0.5f, 0.75f, 3, 1e-5);
    }
}

TEST_P(GemmShapes, DoubleMatchesNaiveForAllTransposes) {
  const auto [m, n, k] = GetParam();
  for (Trans ta : {Trans::no, Trans::yes})
    for (Trans tb : {Trans::no, Trans::yes}) {
      check_against_naive<double>(ta, tb, m, n, k, 1.0, 0.0, 0, 1e-13);
      check_against_naive<double>(ta, tb, m, n, k, 2.0, 1.0, 5, 1e-13);
    }
}

// The MLP 11→256→256→2 shapes (forward X·Wᵀ, dW = dYᵀ·X, dX = dY·W), batch 1, and ragged edges
// around every blocking boundary (micro-tile rows/columns, the k block 256, the B panel 256).
INSTANTIATE_TEST_SUITE_P(Shapes, GemmShapes,
                         ::testing::Values(std::tuple{1, 1, 1}, std::tuple{1, 256, 11}, std::tuple{1, 2, 256},
                                           std::tuple{3, 5, 7}, std::tuple{4, 256, 256}, std::tuple{5, 33, 17},
                                           std::tuple{32, 256, 11}, std::tuple{32, 256, 256}, std::tuple{32, 2, 256},
                                           std::tuple{256, 11, 32}, std::tuple{256, 256, 32}, std::tuple{2, 256, 32},
                                           std::tuple{17, 31, 257}, std::tuple{9, 300, 513}, std::tuple{130, 270, 40},
                                           std::tuple{64, 64, 1}, std::tuple{7, 1, 600}, std::tuple{1, 520, 300},
                                           std::tuple{2, 37, 9}, std::tuple{1, 16, 256}, std::tuple{2, 200, 3},
                                           std::tuple{300, 3, 70}, std::tuple{40, 9, 1030}));

TEST(Gemm, ZeroKScalesC) {
  std::vector<float> c = {1, 2, 3, 4};
  mimic::tensor::gemm(Trans::no, Trans::no, 2, 2, 0, 1.0f, nullptr, 1, nullptr, 2, 2.0f, c.data(), 2);
  EXPECT_EQ(c, (std::vector<float>{2, 4, 6, 8}));
  c = {NAN, NAN, NAN, NAN};
  mimic::tensor::gemm(Trans::no, Trans::no, 2, 2, 0, 1.0f, nullptr, 1, nullptr, 2, 0.0f, c.data(), 2);
  EXPECT_EQ(c, (std::vector<float>{0, 0, 0, 0}));
}

TEST(Gemm, KnownProduct) {
  // [1 2; 3 4] · [5 6; 7 8] = [19 22; 43 50]
  const float a[] = {1, 2, 3, 4}, b[] = {5, 6, 7, 8};
  float c[4];
  mimic::tensor::gemm(Trans::no, Trans::no, 2, 2, 2, 1.0f, a, 2, b, 2, 0.0f, c, 2);
  EXPECT_EQ(c[0], 19);
  EXPECT_EQ(c[1], 22);
  EXPECT_EQ(c[2], 43);
  EXPECT_EQ(c[3], 50);
}

TEST(GemmDeathTest, RejectsShortLeadingDimension) {
  float a[4] = {}, b[4] = {}, c[4] = {};
  EXPECT_DEATH(mimic::tensor::gemm(Trans::no, Trans::no, 2, 2, 2, 1.0f, a, 1, b, 2, 0.0f, c, 2), "lda");
}

}  // namespace
