module;
#include <cstdint>
#include <span>
export module mimic.core:rng;

export namespace mimic::core {

/// The complete state of an Rng: plain data, so it can be saved in a checkpoint and restored.
struct RngState {
  std::uint64_t seed = 0;                 // Philox key
  std::uint64_t stream = 0;               // upper half of the Philox counter: one independent stream per id
  std::uint64_t counter = 0;              // lower half of the Philox counter: blocks drawn so far
  std::uint32_t block[4] = {0, 0, 0, 0};  // the current output block
  std::uint32_t used = 4;                 // words of `block` already consumed (4 = empty)
  std::uint32_t has_spare = 0;            // 1 when `spare` holds the second Box-Muller normal
  double spare = 0.0;
};

/// Counter-based generator (Philox4x32-10). The same (seed, stream) always gives the same
/// sequence on every platform; split() derives independent child streams (one per env, per
/// worker) without consuming numbers from the parent.
class Rng {
 public:
  /// A generator for `seed`, on stream 0.
  explicit Rng(std::uint64_t seed = 0, std::uint64_t stream = 0);
  /// Restores a generator from a saved state.
  static Rng from_state(const RngState& state);

  /// Next 32 random bits.
  std::uint32_t next_u32();
  /// Next 64 random bits.
  std::uint64_t next_u64();
  /// Uniform double in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform double in [low, high).
  double uniform(double low, double high);
  /// Uniform float in [0, 1) with 24 random bits.
  float uniform_float();
  /// Uniform integer in [0, n) without modulo bias (Lemire's method); n > 0.
  std::uint64_t below(std::uint64_t n);
  /// Standard normal (Box-Muller; the second value of each pair is kept for the next call).
  double normal();
  /// Fills `out` with standard normals in float32 (pairs from one Box-Muller draw).
  void fill_normal(std::span<float> out);
  /// Index drawn with probability proportional to `weights` (non-negative, positive sum).
  std::size_t categorical(std::span<const double> weights);
  /// Index drawn from softmax(`logits`) by inverse CDF (exact, one uniform per draw).
  std::size_t categorical_logits(std::span<const float> logits);
  /// Writes a uniformly random permutation of 0..n-1 into `out` (Fisher-Yates).
  void permutation(std::span<std::int64_t> out);
  /// A child generator on a stream derived from this one's stream and `id`.
  [[nodiscard]] Rng split(std::uint64_t id) const;

  /// The full state, for checkpoints and snapshots.
  [[nodiscard]] const RngState& state() const { return state_; }

 private:
  void refill();
  RngState state_;
};

/// Mixes two 64-bit values into one (SplitMix64 finaliser); used to derive stream ids.
std::uint64_t mix64(std::uint64_t a, std::uint64_t b);

}  // namespace mimic::core
