module;
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
module mimic.core;

namespace mimic::core {
namespace {

constexpr std::uint32_t kPhiloxM0 = 0xD2511F53u;
constexpr std::uint32_t kPhiloxM1 = 0xCD9E8D57u;
constexpr std::uint32_t kPhiloxW0 = 0x9E3779B9u;
constexpr std::uint32_t kPhiloxW1 = 0xBB67AE85u;

inline void mulhilo(std::uint32_t a, std::uint32_t b, std::uint32_t& hi, std::uint32_t& lo) {
  const std::uint64_t product = static_cast<std::uint64_t>(a) * b;
  hi = static_cast<std::uint32_t>(product >> 32);
  lo = static_cast<std::uint32_t>(product);
}

// Philox4x32 with 10 rounds (Salmon et al. 2011), counter (c0..c3) and key (k0, k1).
void philox4x32_10(std::uint32_t counter[4], std::uint32_t k0, std::uint32_t k1, std::uint32_t out[4]) {
  std::uint32_t c0 = counter[0], c1 = counter[1], c2 = counter[2], c3 = counter[3];
  for (int round = 0; round < 10; ++round) {
    std::uint32_t hi0, lo0, hi1, lo1;
    mulhilo(kPhiloxM0, c0, hi0, lo0);
    mulhilo(kPhiloxM1, c2, hi1, lo1);
    const std::uint32_t n0 = hi1 ^ c1 ^ k0;
    const std::uint32_t n2 = hi0 ^ c3 ^ k1;
    c0 = n0;
    c1 = lo1;
    c2 = n2;
    c3 = lo0;
    k0 += kPhiloxW0;
    k1 += kPhiloxW1;
  }
  out[0] = c0;
  out[1] = c1;
  out[2] = c2;
  out[3] = c3;
}

}  // namespace

std::uint64_t mix64(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a + 0x9E3779B97F4A7C15ull * (b + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Rng::Rng(std::uint64_t seed, std::uint64_t stream) {
  state_.seed = seed;
  state_.stream = stream;
}

Rng Rng::from_state(const RngState& state) {
  Rng rng;
  rng.state_ = state;
  return rng;
}

void Rng::refill() {
  std::uint32_t counter[4] = {
      static_cast<std::uint32_t>(state_.counter), static_cast<std::uint32_t>(state_.counter >> 32),
      static_cast<std::uint32_t>(state_.stream), static_cast<std::uint32_t>(state_.stream >> 32)};
  philox4x32_10(counter, static_cast<std::uint32_t>(state_.seed), static_cast<std::uint32_t>(state_.seed >> 32),
                state_.block);
  ++state_.counter;
  state_.used = 0;
}

std::uint32_t Rng::next_u32() {
  if (state_.used >= 4) refill();
  return state_.block[state_.used++];
}

std::uint64_t Rng::next_u64() {
  const std::uint64_t hi = next_u32();
  const std::uint64_t lo = next_u32();
  return (hi << 32) | lo;
}

double Rng::uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

double Rng::uniform(double low, double high) { return low + (high - low) * uniform(); }

float Rng::uniform_float() { return static_cast<float>(next_u32() >> 8) * 0x1.0p-24f; }

std::uint64_t Rng::below(std::uint64_t n) {
  check(n > 0, "Rng::below needs n > 0");
  // Lemire's nearly-divisionless method on 64 bits, using the 128-bit product.
  std::uint64_t x = next_u64();
  unsigned __int128 m = static_cast<unsigned __int128>(x) * n;
  std::uint64_t low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      x = next_u64();
      m = static_cast<unsigned __int128>(x) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

double Rng::normal() {
  if (state_.has_spare != 0) {
    state_.has_spare = 0;
    return state_.spare;
  }
  // 1 - uniform() is in (0, 1], so the log is finite.
  const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));
  const double angle = 2.0 * std::numbers::pi * uniform();
  state_.spare = radius * std::sin(angle);
  state_.has_spare = 1;
  return radius * std::cos(angle);
}

void Rng::fill_normal(std::span<float> out) {
  std::size_t i = 0;
  for (; i + 1 < out.size(); i += 2) {
    const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));
    const double angle = 2.0 * std::numbers::pi * uniform();
    out[i] = static_cast<float>(radius * std::cos(angle));
    out[i + 1] = static_cast<float>(radius * std::sin(angle));
  }
  if (i < out.size()) out[i] = static_cast<float>(normal());
}

std::size_t Rng::categorical(std::span<const double> weights) {
  check(!weights.empty(), "Rng::categorical needs at least one weight");
  double total = 0.0;
  for (double w : weights) total += w;
  check(total > 0.0 && std::isfinite(total), "Rng::categorical needs a positive finite weight sum");
  const double u = uniform() * total;
  double cumulative = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    cumulative += weights[i];
    if (u < cumulative) return i;
  }
  // Round-off can leave u just above the last partial sum: return the last positive weight.
  for (std::size_t i = weights.size(); i-- > 0;) {
    if (weights[i] > 0.0) return i;
  }
  return weights.size() - 1;
}

std::size_t Rng::categorical_logits(std::span<const float> logits) {
  check(!logits.empty(), "Rng::categorical_logits needs at least one logit");
  double max_logit = logits[0];
  for (float l : logits) max_logit = std::fmax(max_logit, static_cast<double>(l));
  double total = 0.0;
  for (float l : logits) total += std::exp(static_cast<double>(l) - max_logit);
  const double u = uniform() * total;
  double cumulative = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    cumulative += std::exp(static_cast<double>(logits[i]) - max_logit);
    if (u < cumulative) return i;
  }
  return logits.size() - 1;
}

void Rng::permutation(std::span<std::int64_t> out) {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<std::int64_t>(i);
  for (std::size_t i = out.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(below(i));
    const std::int64_t tmp = out[i - 1];
    out[i - 1] = out[j];
    out[j] = tmp;
  }
}

Rng Rng::split(std::uint64_t id) const { return Rng(state_.seed, mix64(state_.stream, id)); }

}  // namespace mimic::core
