module;
#include <span>
export module mimic.envs.maniskill:controller;
import :spec;

export namespace mimic::envs::maniskill {

/// The action box of a mode (act_dim entries each): [-1, 1] for the normalised controllers;
/// pd_joint_pos's arm part is the URDF joint range (ManiSkill's Box; it does not clip).
void action_bounds(ControlMode mode, std::span<double> low, std::span<double> high);

/// The finger target ManiSkill's PDJointPosMimicController sets for gripper action `a`:
/// 0.015 + 0.025 clip(a, -1, 1), from -0.01 (closed, with squeeze) to 0.04 (open).
double gripper_target(double a);

/// ManiSkill's set_action for one env: the 9 drive targets `action` commands from the measured
/// joint positions `qpos` (9). Arm: pd_joint_delta_pos qpos + 0.1 clip(a); pd_joint_pos a as
/// given; pd_ee_delta_pos / pd_ee_delta_pose the IK solution for the TCP target built from the
/// measured TCP pose (root frame; `use_target` = False), or the measured arm qpos when CLIK fails.
/// Both fingers get gripper_target(last entry). Returns false when the IK failed.
bool drive_targets(ControlMode mode, IkSolver ik, std::span<const double> action, std::span<const double> qpos,
                   std::span<double> targets);

}  // namespace mimic::envs::maniskill
