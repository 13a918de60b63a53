module;
#include <memory>
export module mimic.envs.reacher:expert;
import mimic.envs.api;

export namespace mimic::envs::reacher {

/// Gains of the analytic Reacher expert.
struct ReacherExpertOptions {
  double kp = 225.0;       // joint stiffness, rad/s^2 per rad (natural frequency 15 rad/s)
  double kd = 30.0;        // joint damping, rad/s^2 per rad/s (critically damped)
  double noise_std = 0.0;  // Gaussian action noise sigma, added after the controller (not clipped:
                           // the env clamps ctrl, rewards see the noisy action)
};

/// Analytic expert for both Reacher versions (reads obs[0:8], so 10- and 11-D observations):
/// inverse kinematics of the 2-link arm to the target (the elbow solution closer to the current
/// joints, joint1 kept inside its +-3 rad range) and a PD law in joint space whose torque
/// cancels the joint damping: u = (kp * e + (1 - kd) * q') / 200. Stateless apart from the
/// noise streams (env i draws from Rng(seed).split(i)), so it labels any state (DAgger).
std::unique_ptr<Expert> make_reacher_expert(const ReacherExpertOptions& options = {});

}  // namespace mimic::envs::reacher
