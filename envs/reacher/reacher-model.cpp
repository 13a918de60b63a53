module;
#include <vector>
module mimic.envs.reacher;
import mimic.physics.bullet;

namespace mimic::envs::reacher {

namespace bt = physics::bullet;

bt::ArticulationDesc reacher_model(bool legacy_capsule_inertia) {
  // MuJoCo 2.2.2's compiled capsule (r = 0.01, 0.1 long) and fingertip sphere (r = 0.01).
  // Legacy: MuJoCo 2.1.0 treated a capsule as a cylinder of length L + r (docs/environments.md §2.9).
  const double link_mass = legacy_capsule_inertia ? 0.034557519189487726 : 0.035604716740684321;
  const double link_izz = legacy_capsule_inertia ? 3.5709436495803979e-5 : 3.9175660390264734e-5;
  const double link_ixx = legacy_capsule_inertia ? 0.5 * link_mass * 1e-4 : 1.7383479349863525e-6;
  const bt::Body link{link_mass, {0.05, 0.0, 0.0}, {link_ixx, link_izz, link_izz}};
  const double tip_i = 1.6755160819145565e-7;
  const bt::Body fingertip{0.0041887902047863914, {kLink1Length, 0.0, 0.0}, {tip_i, tip_i, tip_i}};

  bt::ArticulationDesc d;
  // Gravity is along -z, normal to the arm plane: it produces no joint torque, but it is kept
  // so the chain is the model as written.
  d.chain.gravity = {0.0, 0.0, -9.81};
  // body0 sits at (0, 0, 0.01); body1 at 0.1 along link 0; the fingertip body is rigidly fixed
  // to link 1, so it is merged into it (one link fewer for Bullet's ABA).
  d.chain.links.push_back({bt::JointType::revolute, {0.0, 0.0, 1.0}, {0.0, 0.0, 0.01}, link});
  d.chain.links.push_back(
      {bt::JointType::revolute, {0.0, 0.0, 1.0}, {kLink0Length, 0.0, 0.0}, bt::combine(link, fingertip)});
  bt::DofParams joint0;
  joint0.armature = 1.0;
  joint0.damping = kJointDamping;
  joint0.gear = kGear;
  joint0.ctrl_low = -1.0;
  joint0.ctrl_high = 1.0;
  bt::DofParams joint1 = joint0;
  joint1.limited = true;
  joint1.range_low = -kJoint1Range;
  joint1.range_high = kJoint1Range;
  d.dofs = {joint0, joint1};
  d.timestep = 0.01;
  d.substeps = 2;
  return d;
}

}  // namespace mimic::envs::reacher
