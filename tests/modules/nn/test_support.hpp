// Helpers shared by the nn tests.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace test_support {

// max |a − b| / max |b| (floored at 1e-30): the relative error of a whole output or gradient.
template <class A, class B>
double rel_err(const A& a, const B& b) {
  double num = 0, den = 1e-30;
  for (std::size_t i = 0; i < b.size(); ++i) {
    num = std::max(num, std::abs(double(a[i]) - double(b[i])));
    den = std::max(den, std::abs(double(b[i])));
  }
  return num / den;
}

}  // namespace test_support
