module;
#include <cstdint>
#include <memory>
#include <source_location>
#include <span>
#include <vector>
export module mimic.envs.reacher:expert;
import mimic.core;
import mimic.envs.api;

export namespace mimic::envs::reacher {

/// Gains of the analytic Reacher expert.
struct ReacherExpertOptions {
  double kp = 225.0;        // joint stiffness, rad/s^2 per rad (natural frequency 15 rad/s)
  double kd = 30.0;         // joint damping, rad/s^2 per rad/s (critically damped)
  double noise_std = 0.0;   // Gaussian action noise sigma, added after the controller (not clipped:
                            // the env clamps ctrl, rewards see the noisy action)
};

/// Analytic expert for both Reacher versions (reads obs[0:8], so 10- and 11-D observations):
/// inverse kinematics of the 2-link arm to the target (the elbow solution closer to the current
/// joints, joint1 kept inside its +-3 rad range) and a PD law in joint space whose torque
/// cancels the joint damping: u = (kp * e + (1 - kd) * q') / 200. Stateless apart from the
/// noise streams (env i draws from Rng(seed).split(i)), so it labels any state (DAgger).
std::unique_ptr<Expert> make_reacher_expert(const ReacherExpertOptions& options = {});

}  // namespace mimic::envs::reacher

namespace mimic::envs::reacher {

// Module-internal: the action noise both Reacher experts (analytic, course MLP) add, unclipped,
// after their controller. Env i draws from Rng(seed).split(i), one normal per action component.
class ActionNoise {
 public:
  // One stream per env; called from Expert::prepare.
  void prepare(int n_envs, std::uint64_t seed);
  // action[k] += sigma * N(0, 1) for k = 0, 1, ... from env i's stream; sigma 0 draws nothing.
  // `who` names the expert in the misuse message (act before prepare), which points at the caller.
  void add(int i, double sigma, std::span<double> action, const char* who,
           std::source_location where = std::source_location::current());

 private:
  std::vector<core::Rng> streams_;  // (n_envs)
};

}  // namespace mimic::envs::reacher
