module;
#include <memory>
export module mimic.envs.maniskill:env;
import :spec;
import mimic.envs.api;

export namespace mimic::envs::maniskill {

/// ManiSkill 3's PushCube-v1 / PickCube-v1 (obs_mode "state", CPU backend) on Bullet: the Panda on
/// its table (physics::bullet::TabletopWorld), 100 Hz physics, 20 Hz control (dt 0.05, five
/// physics steps per step), the chosen controller, ManiSkill's reset distribution (mimic's RNG),
/// observation (35 / 42), evaluation (success; terminated = success), reward mode and TimeLimit.
/// State layout in EnvData: see kNq / kNv / kAuxDim. Reset reports is_grasped = 0 (ManiSkill's
/// reset re-reports the previous episode's last contacts; the port does not reproduce that).
/// A non-finite action, or a step that would make the state non-finite, leaves the state
/// unchanged and sets invalid = terminated = 1 with reward 0. Stepping allocates nothing after
/// the first call of each concurrent caller (one Bullet world per caller, reused).
std::unique_ptr<Env> make_maniskill_env(const ManiSkillOptions& options = {});

}  // namespace mimic::envs::maniskill
