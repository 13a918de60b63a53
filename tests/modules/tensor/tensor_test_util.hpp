// Helpers shared by the mimic.tensor tests (included before the imports).
#pragma once
#include <cstdint>
#include <vector>

namespace tensor_test {

// Deterministic pseudo-random values in [-1, 1) without depending on the module under test.
template <class T>
std::vector<T> random_values(std::int64_t n, std::uint64_t seed) {
  std::vector<T> v(static_cast<std::size_t>(n));
  std::uint64_t s = seed * 6364136223846793005ull + 1442695040888963407ull;
  for (auto& x : v) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    x = static_cast<T>(static_cast<double>(s >> 11) / 9007199254740992.0 * 2.0 - 1.0);
  }
  return v;
}

}  // namespace tensor_test
