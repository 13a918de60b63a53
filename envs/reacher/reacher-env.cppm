module;
#include <memory>
#include <string>
export module mimic.envs.reacher:env;
import mimic.envs.api;
import mimic.physics.bullet;

export namespace mimic::envs::reacher {

/// Which Gymnasium Reacher semantics to reproduce (docs/environments.md §2.3, §2.4).
enum class Version {
  v5,  ///< 10-D observation, reward on the post-step state (default)
  v4,  ///< 11-D observation (last entry = 0), reward on the pre-step state: the course layout
};

/// Options of the Reacher environment.
struct ReacherOptions {
  Version version = Version::v5;
  /// gym 0.19 `Reacher-v2` capsule mass/inertia (MuJoCo 2.1.0's cylinder approximation,
  /// docs/environments.md §2.9); the course's expert data was recorded with it.
  bool legacy_capsule_inertia = false;
  double reward_dist_weight = 1.0;     // v5 only (v4 fixes both weights at 1)
  double reward_control_weight = 1.0;  // v5 only; the code default is 1 (the docstring's 0.1 is wrong)
  int max_steps = 50;                  // TimeLimit
  std::string name;                    // spec name; empty = "reacher" / "reacher-v4"
};

/// Reacher constants used by the experts (docs/environments.md §2.1).
inline constexpr double kLink0Length = 0.1;   // joint0 to joint1
inline constexpr double kLink1Length = 0.11;  // joint1 to the fingertip
inline constexpr double kGear = 200.0;
inline constexpr double kJointDamping = 1.0;
inline constexpr double kJoint1Range = 3.0;
inline constexpr double kSuccessDistance = 0.1;  // the course's final-distance criterion

/// The arm (joint0, joint1) as a Bullet articulation: links, armature 1, damping 1, gear 200,
/// joint1 soft limit, RK4 at 0.01 with 2 substeps. The fingertip sphere is merged into link 1.
physics::bullet::ArticulationDesc reacher_model(bool legacy_capsule_inertia);

/// Builds a Reacher environment. State layout as MuJoCo: qpos = (joint0, joint1, target_x,
/// target_y), qvel likewise; aux_dim = 0. Observation index 8, 9 (v4 also 10) is the fingertip
/// minus the target, with the fingertip read at the last RK4 stage (MuJoCo's stale xpos). Info:
/// success = distance < 0.1 at the current state (at the final step: the course criterion),
/// distance = |fingertip - target|, reward terms {reward_dist, reward_ctrl}. Rewards use the raw
/// action (in double precision), the torque the clamped one. A non-finite action, or a step that
/// would make the state non-finite, leaves the state unchanged and sets invalid = terminated = 1.
/// The Bullet chain is each EnvData's workspace: one instance steps separate EnvData on separate
/// threads without locks.
std::unique_ptr<Env> make_reacher(const ReacherOptions& options = {});

}  // namespace mimic::envs::reacher
