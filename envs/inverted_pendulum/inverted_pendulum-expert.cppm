module;
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>
export module mimic.envs.inverted_pendulum:expert;
import mimic.core;
import mimic.envs.api;
import :env;

export namespace mimic::envs::inverted_pendulum {

/// Weights of the pendulum LQR, on the state (x, theta, x', theta') and the action.
struct LqrOptions {
  std::array<double, 4> q{1.0, 10.0, 0.1, 0.1};  // (4) diagonal state weight
  double r = 0.1;                                // action weight
  double noise_std = 0.0;                        // Gaussian action noise sigma, added before the clamp to +-3
  bool legacy_capsule_inertia = false;           // linearise the legacy model instead
};

/// Discrete-time LQR for InvertedPendulum. At construction it finds the true equilibrium (the
/// pole's 1 mm offset tilts it to theta ~ -1.7e-3), linearises the env's own one-step map (RK4,
/// Bullet dynamics) there by central differences, and solves the discrete Riccati equation by
/// the doubling algorithm (then checks the closed loop is stable). act: u = clip(-K (obs - s_eq) + noise, -3, 3).
class Lqr final : public Expert {
 public:
  /// Builds the controller (linearisation and Riccati solve happen here).
  explicit Lqr(const LqrOptions& options = {});
  /// Seeds the per-env noise streams (env i: Rng(seed).split(i)).
  void prepare(int n_envs, std::uint64_t seed) override;
  /// Stateless: nothing to do.
  void begin_episode(int i, std::span<const double> obs) override;
  /// Writes the clamped LQR action for a 4-D observation.
  void act(int i, std::span<const double> obs, std::span<double> action) override;
  /// The feedback gain K (1 x 4).
  [[nodiscard]] const std::array<double, 4>& gain() const { return gain_; }
  /// The equilibrium state the controller regulates to.
  [[nodiscard]] const std::array<double, 4>& equilibrium() const { return equilibrium_; }

 private:
  LqrOptions options_;
  std::array<double, 4> gain_{};
  std::array<double, 4> equilibrium_{};
  std::vector<core::Rng> noise_;  // (n_envs)
};

/// The LQR expert as an Expert handle.
std::unique_ptr<Expert> make_inverted_pendulum_expert(const LqrOptions& options = {});

}  // namespace mimic::envs::inverted_pendulum
