module;
#include <memory>
#include <string>
export module mimic.envs.inverted_pendulum:env;
import mimic.envs.api;
import mimic.physics.bullet;

export namespace mimic::envs::inverted_pendulum {

/// Which Gymnasium InvertedPendulum reward to reproduce (docs/environments.md §3.3).
enum class Version {
  v5,  ///< reward 1 per step, 0 on the terminating step (default)
  v4,  ///< reward 1 on every step, the terminating one included (v4, gym -v2, the course)
};

/// Options of the InvertedPendulum environment.
struct InvertedPendulumOptions {
  Version version = Version::v5;
  int max_steps = 1000;             // TimeLimit; the course's rollouts use 200
  double reset_noise_scale = 0.01;  // U(-s, s) on qpos and qvel at reset
  /// gym 0.19 `-v2` masses (MuJoCo 2.1.0's capsule-as-cylinder rule, docs/environments.md §3.2); derived,
  /// never checked against recorded data.
  bool legacy_capsule_inertia = false;
  std::string name;  // spec name; empty = "inverted-pendulum" / "inverted-pendulum-v4"
};

/// Pendulum constants used by the expert and tests (docs/environments.md §3.1).
inline constexpr double kGear = 100.0;
inline constexpr double kCtrlLimit = 3.0;
inline constexpr double kTerminationAngle = 0.2;

/// The cart (slider) and pole (hinge about +y) as a Bullet articulation: damping 1 on both
/// joints, motor gear 100 on the slider (ctrl +-3), soft limits +-1 m and +-90 degrees, RK4 at
/// 0.02 with 2 substeps, gravity 9.81.
physics::bullet::ArticulationDesc inverted_pendulum_model(bool legacy_capsule_inertia);

/// Builds an InvertedPendulum environment: qpos = (slider x, hinge theta), qvel likewise,
/// obs = (x, theta, x', theta'), action (1) in [-3, 3] (clamped by the model, as MuJoCo).
/// terminated = |theta| > 0.2 after the step. Info: success = the episode reached max_steps
/// without terminating (set on that last step), distance = |theta|, reward term
/// {reward_survive}. A non-finite action or a step that would make the state non-finite leaves
/// the state unchanged and sets invalid = terminated = 1. The Bullet chain is each EnvData's
/// workspace: one instance steps separate EnvData on separate threads without locks.
std::unique_ptr<Env> make_inverted_pendulum(const InvertedPendulumOptions& options = {});

/// The same, with the episode cap set to `max_steps` (the course uses 200).
std::unique_ptr<Env> make_inverted_pendulum(int max_steps, Version version = Version::v5);

}  // namespace mimic::envs::inverted_pendulum
