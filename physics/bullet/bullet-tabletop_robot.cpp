module;
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <Eigen/Dense>

#include <array>
#include <memory>
#include <vector>
module mimic.physics.bullet;
import :panda_urdf;
import :tabletop_scene;
import mimic.core;

namespace mimic::physics::bullet::scene {
namespace {

enum class Joint { revolute, prismatic, fixed };

// One Bullet link: its URDF inertial, parent link (-1 = base), joint frame in the parent's URDF
// frame, joint type and axis (in the joint frame = the child's URDF frame at q = 0).
struct LinkSpec {
  int inertial;
  int parent;
  btTransform joint;
  Joint type;
  btVector3 axis;
};

btQuaternion about(const btVector3& axis, double angle) { return btQuaternion(axis, angle); }

std::array<LinkSpec, kLinks> link_specs() {
  std::array<LinkSpec, kLinks> specs;
  for (int k = 0; k < 7; ++k) {
    const auto& j = urdf::kArmJoints[k];
    specs[k] = {k + 1, k - 1, btTransform(about({1, 0, 0}, j.roll), btVector3(j.xyz[0], j.xyz[1], j.xyz[2])),
                Joint::revolute, btVector3(0, 0, 1)};
  }
  // link8 has no inertial: the hand hangs from link7 directly (panda_joint8 + panda_hand_joint).
  specs[kHand] = {8, 6, btTransform(about({0, 0, 1}, urdf::kHandYaw), btVector3(0, 0, urdf::kLink8Z)), Joint::fixed,
                  btVector3(0, 0, 0)};
  const btTransform finger(btQuaternion::getIdentity(), btVector3(0, 0, urdf::kFingerZ));
  specs[kLeftFinger] = {9, kHand, finger, Joint::prismatic, btVector3(0, 1, 0)};
  specs[kRightFinger] = {10, kHand, finger, Joint::prismatic, btVector3(0, -1, 0)};
  return specs;
}

// btMultiBody links are principal-axis COM frames: F = (eigenvectors of the URDF tensor, COM).
btTransform inertial_frame(const urdf::Inertial& in, btVector3& principal) {
  Eigen::Matrix3d tensor;
  tensor << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(tensor);
  core::check(eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > 0.0,
              "Panda inertial: tensor must be positive definite");
  Eigen::Matrix3d v = eig.eigenvectors();
  if (v.determinant() < 0.0) v.col(2) = -v.col(2);  // a rotation, not a reflection
  principal = btVector3(eig.eigenvalues()[0], eig.eigenvalues()[1], eig.eigenvalues()[2]);
  const btMatrix3x3 basis(v(0, 0), v(0, 1), v(0, 2), v(1, 0), v(1, 1), v(1, 2), v(2, 0), v(2, 1), v(2, 2));
  return btTransform(basis, btVector3(in.com[0], in.com[1], in.com[2]));
}

void setup_link(Scene& s, int i, const LinkSpec& spec) {
  btVector3 principal;
  const urdf::Inertial& in = urdf::kInertials[spec.inertial];
  s.inertial[i] = inertial_frame(in, principal);
  const btTransform parent = spec.parent < 0 ? btTransform::getIdentity() : s.inertial[spec.parent];
  // URDF2Bullet's mapping: the joint frame seen from the parent's COM frame, and the child's URDF
  // frame seen from its own COM frame.
  const btTransform in_a = parent.inverse() * spec.joint;
  const btTransform in_b = s.inertial[i].inverse();
  const btQuaternion parent_to_this = in_b.getRotation() * in_a.inverse().getRotation();
  const btVector3 axis = quatRotate(in_b.getRotation(), spec.axis);
  btMultiBody& mb = *s.robot;
  switch (spec.type) {
    case Joint::revolute:
      mb.setupRevolute(i, in.mass, principal, spec.parent, parent_to_this, axis, in_a.getOrigin(), -in_b.getOrigin(),
                       true);
      break;
    case Joint::prismatic:
      mb.setupPrismatic(i, in.mass, principal, spec.parent, parent_to_this, axis, in_a.getOrigin(), -in_b.getOrigin(),
                        true);
      break;
    case Joint::fixed:
      mb.setupFixed(i, in.mass, principal, spec.parent, parent_to_this, in_a.getOrigin(), -in_b.getOrigin());
      break;
  }
}

// A shape placed in a link's URDF frame.
struct Part {
  btCollisionShape* shape;
  btTransform where;
};

btCollisionShape* keep(Scene& s, std::unique_ptr<btCollisionShape> shape) {
  s.shapes.push_back(std::move(shape));
  return s.shapes.back().get();
}

// franka_ros's self-collision capsules (docs/manipulation.md Part A §2.3): centre, axis (0 = x, 2 = z),
// radius, length between the sphere centres, in the link's frame rotated by `yaw` about z.
Part capsule(Scene& s, btVector3 centre, int axis, double radius, double length, double yaw = 0.0) {
  std::unique_ptr<btCollisionShape> shape;
  if (axis == 0)
    shape = std::make_unique<btCapsuleShapeX>(radius, length);
  else
    shape = std::make_unique<btCapsuleShapeZ>(radius, length);
  const btQuaternion rot = about({0, 0, 1}, yaw);
  return {keep(s, std::move(shape)), btTransform(rot, quatRotate(rot, centre))};
}

Part box(Scene& s, btVector3 centre, btVector3 half, double roll = 0.0) {
  return {keep(s, std::make_unique<btBoxShape>(half)), btTransform(about({1, 0, 0}, roll), centre)};
}

std::vector<Part> link_parts(Scene& s, int link) {
  constexpr double kQuarterPi = urdf::kQuarterPi;
  switch (link) {
    case 1:
      return {capsule(s, {0, 0, 0}, 2, 0.06, 0.12)};
    case 2:
      return {capsule(s, {0, 0, -0.145}, 2, 0.06, 0.15)};
    case 3:
      return {capsule(s, {0, 0, 0}, 2, 0.06, 0.12)};
    case 4:
      return {capsule(s, {0, 0, -0.26}, 2, 0.06, 0.10), capsule(s, {0, 0.08, -0.13}, 2, 0.025, 0.14)};
    case 5:
      return {capsule(s, {0, 0, -0.03}, 2, 0.05, 0.08)};
    case 6:
      return {capsule(s, {0, 0, 0.01}, 2, 0.04, 0.14, kQuarterPi),
              capsule(s, {0.06, 0, 0.082}, 0, 0.03, 0.01, kQuarterPi)};
    case kHand:  // the convex hull's AABB (docs/manipulation.md Part B §2): bottom 0.0374 above the TCP
      return {box(s, {0, -0.0018, 0.02005}, {0.0316, 0.1022, 0.04595})};
    case kLeftFinger:
    case kRightFinger: {
      const double side = link == kLeftFinger ? 1.0 : -1.0;
      std::vector<Part> parts;
      for (const urdf::FingerBox& b : urdf::kFingerBoxes)
        parts.push_back(box(s, {b.center[0], side * b.center[1], b.center[2]},
                            {0.5 * b.size[0], 0.5 * b.size[1], 0.5 * b.size[2]}, side * b.roll));
      return parts;
    }
    default:
      return {};  // link1 (index 0) sits on the table and never reaches the workspace
  }
}

void add_collider(Scene& s, int link) {
  const std::vector<Part> parts = link_parts(s, link);
  if (parts.empty()) return;
  auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(parts.size()));
  const btTransform to_com = s.inertial[link].inverse();
  for (const Part& p : parts) compound->addChildShape(to_com * p.where, p.shape);
  btCollisionShape* shape = keep(s, std::move(compound));
  auto collider = std::make_unique<btMultiBodyLinkCollider>(s.robot.get(), link);
  collider->setCollisionShape(shape);
  const bool finger = link == kLeftFinger || link == kRightFinger;
  set_material(*collider, finger ? s.def.finger_friction : s.def.friction, finger ? s.def.finger_patch_radius : 0.0);
  s.world->addCollisionObject(collider.get(), kRobotGroup, kTableGroup | kCubeGroup);
  s.robot->getLink(link).m_collider = collider.get();
  s.colliders.push_back(std::move(collider));
}

}  // namespace

void build_robot(Scene& s) {
  const std::array<LinkSpec, kLinks> specs = link_specs();
  const urdf::Inertial& base = urdf::kInertials[0];
  // The base is fixed: its mass and inertia never enter the dynamics; its frame is link0's URDF frame.
  s.robot = std::make_unique<btMultiBody>(kLinks, base.mass, btVector3(base.ixx, base.iyy, base.izz), true, false);
  s.robot->setBaseWorldTransform(
      btTransform(btQuaternion::getIdentity(), btVector3(kPandaBaseWorld[0], kPandaBaseWorld[1], kPandaBaseWorld[2])));
  for (int i = 0; i < kLinks; ++i) setup_link(s, i, specs[i]);
  btMultiBody& mb = *s.robot;
  mb.finalizeMultiDof();
  mb.setLinearDamping(s.def.link_damping);
  mb.setAngularDamping(s.def.link_damping);
  mb.setHasSelfCollision(false);
  mb.setCanSleep(false);
  mb.setUseGyroTerm(true);
  s.world->addMultiBody(s.robot.get(), kRobotGroup, kTableGroup | kCubeGroup);
  for (int i = 0; i < kLinks; ++i) add_collider(s, i);
  for (int j = 0; j < kPandaDofs; ++j) {
    const int link = kDofLink[j];
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(s.robot.get(), link, kPandaLower[j], kPandaUpper[j]);
    limit->finalizeMultiDof();  // allocates its rows now, so set_robot can clear their impulses
    s.world->addMultiBodyConstraint(limit.get());
    s.limits.push_back(std::move(limit));
  }
}

}  // namespace mimic::physics::bullet::scene
