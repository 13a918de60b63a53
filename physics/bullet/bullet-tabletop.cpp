module;
#include <BulletCollision/BroadphaseCollision/btSimpleBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletDynamics/ConstraintSolver/btContactSolverInfo.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <Eigen/Dense>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>
module mimic.physics.bullet;
import :tabletop_scene;
import mimic.core;

namespace mimic::physics::bullet {

struct TabletopWorld::Impl : scene::Scene {};

namespace {

std::atomic<std::uint32_t> g_generation{0};

// ManiSkill's table: one static box, top face at z = 0 (docs/manipulation.md Part A §1).
constexpr double kTableHalf[3] = {0.6045, 1.209, 0.45982145};
constexpr double kTableCenter[3] = {-0.12, 0.0, -0.45982145};

btRigidBody& cube_of(const scene::Scene& s, CubeId id) {
  core::check(id.generation == s.generation && id.index < s.cubes.size(), "TabletopWorld: stale or foreign CubeId");
  return *s.cubes[id.index];
}

void make_world(scene::Scene& s) {
  scene::install_material_combiners();
  s.config = std::make_unique<btDefaultCollisionConfiguration>();
  s.dispatcher = std::make_unique<btCollisionDispatcher>(s.config.get());
  // A simple broadphase finds pairs in the fixed order of the objects, so after clear_contacts
  // the pair (and manifold) order depends on the bodies alone, not on the world's history.
  s.broadphase = std::make_unique<btSimpleBroadphase>(64);
  s.solver = std::make_unique<scene::ImplicitDriveSolver>(s);
  s.world = std::make_unique<scene::RobotWithoutGravityWorld>(s, s.dispatcher.get(), s.broadphase.get(), s.solver.get(),
                                                              s.config.get());
  s.world->setGravity(btVector3(0, 0, s.def.gravity));
  s.world->getDispatchInfo().m_deterministicOverlappingPairs = true;
  btContactSolverInfo& info = s.world->getSolverInfo();
  info.m_numIterations = s.def.solver_iterations;
  // Warm starting (rigid contacts only: the articulation's rows are re-based on the drives'
  // response each step) carries impulses from one step to the next; set_robot/set_cube drop
  // them with the contacts, so a run of steps still depends on the written state alone.
  info.m_solverMode = SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_SIMD | SOLVER_USE_WARMSTARTING;
  info.m_timeStep = s.def.dt;
}

void add_table(scene::Scene& s) {
  s.shapes.push_back(std::make_unique<btBoxShape>(btVector3(kTableHalf[0], kTableHalf[1], kTableHalf[2])));
  s.table = std::make_unique<btCollisionObject>();
  s.table->setCollisionShape(s.shapes.back().get());
  s.table->setWorldTransform(
      btTransform(btQuaternion::getIdentity(), btVector3(kTableCenter[0], kTableCenter[1], kTableCenter[2])));
  scene::set_material(*s.table, s.def.friction, 0.0);
  s.world->addCollisionObject(s.table.get(), scene::kTableGroup, scene::kRobotGroup | scene::kCubeGroup);
}

// Drops everything the solver remembers between steps: contacts with their impulses and the
// limits' last impulses.
void forget(scene::Scene& s) {
  for (auto& l : s.limits)
    for (int r = 0; r < l->getNumRows(); ++r) l->internalSetAppliedImpulse(r, 0.0);
  scene::clear_contacts(s);
}

}  // namespace

TabletopWorld::TabletopWorld(const TabletopDef& def) : impl_(std::make_unique<Impl>()) {
  core::check(def.dt > 0.0 && def.solver_iterations > 0, "TabletopWorld: dt and solver_iterations must be positive");
  Impl& s = *impl_;
  s.def = def;
  s.generation = ++g_generation;
  make_world(s);
  scene::build_robot(s);
  add_table(s);
  const std::array<double, kPandaDofs> zeros{};
  set_robot(kPandaRest, zeros);
  set_drive_targets(kPandaRest);
}

TabletopWorld::~TabletopWorld() {
  if (!impl_) return;
  Impl& s = *impl_;
  // Bullet does not own what was added: detach everything before the owners go.
  for (auto& c : s.cubes) s.world->removeRigidBody(c.get());
  s.world->removeCollisionObject(s.table.get());
  for (auto& l : s.limits) s.world->removeMultiBodyConstraint(l.get());
  for (auto& c : s.colliders) s.world->removeCollisionObject(c.get());
  s.world->removeMultiBody(s.robot.get());
}

TabletopWorld::TabletopWorld(TabletopWorld&& other) noexcept = default;
TabletopWorld& TabletopWorld::operator=(TabletopWorld&& other) noexcept = default;

const TabletopDef& TabletopWorld::def() const { return impl_->def; }

CubeId TabletopWorld::add_cube(const CubeDef& def) {
  Impl& s = *impl_;
  core::check(def.half_size > 0.0 && def.density > 0.0, "TabletopWorld::add_cube: size and density must be positive");
  const double h = def.half_size;
  s.shapes.push_back(std::make_unique<btBoxShape>(btVector3(h, h, h)));
  btCollisionShape* shape = s.shapes.back().get();
  const double mass = def.density * 8.0 * h * h * h;
  const double inertia = mass * (2.0 * h) * (2.0 * h) / 6.0;  // m (a^2 + a^2) / 12, edge a = 2h
  btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, btVector3(inertia, inertia, inertia));
  auto body = std::make_unique<btRigidBody>(info);
  body->setDamping(0.0, def.angular_damping);
  body->setActivationState(DISABLE_DEACTIVATION);
  body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
  scene::set_material(*body, s.def.friction, 0.0);
  s.world->addRigidBody(body.get(), scene::kCubeGroup, scene::kRobotGroup | scene::kTableGroup | scene::kCubeGroup);
  s.cubes.push_back(std::move(body));
  return CubeId{static_cast<std::uint32_t>(s.cubes.size() - 1), s.generation};
}

double TabletopWorld::cube_mass(CubeId id) const { return 1.0 / cube_of(*impl_, id).getInvMass(); }

void TabletopWorld::set_robot(std::span<const double> qpos, std::span<const double> qvel) {
  Impl& s = *impl_;
  core::check(qpos.size() == kPandaDofs && qvel.size() == kPandaDofs, "TabletopWorld::set_robot: needs 9 + 9 values");
  btMultiBody& mb = *s.robot;
  for (int j = 0; j < kPandaDofs; ++j) {
    mb.setJointPos(scene::kDofLink[j], qpos[j]);
    mb.setJointVel(scene::kDofLink[j], qvel[j]);
  }
  mb.clearForcesAndTorques();
  mb.clearConstraintForces();
  mb.forwardKinematics(s.scratch_q, s.scratch_m);
  mb.updateCollisionObjectWorldTransforms(s.scratch_q, s.scratch_m);
  forget(s);
}

void TabletopWorld::robot(std::span<double> qpos, std::span<double> qvel) const {
  const Impl& s = *impl_;
  core::check(qpos.size() == kPandaDofs && qvel.size() == kPandaDofs, "TabletopWorld::robot: needs 9 + 9 values");
  for (int j = 0; j < kPandaDofs; ++j) {
    qpos[j] = s.robot->getJointPos(scene::kDofLink[j]);
    qvel[j] = s.robot->getJointVel(scene::kDofLink[j]);
  }
}

void TabletopWorld::set_cube(CubeId id, const BodyState& state) {
  Impl& s = *impl_;
  btRigidBody& body = cube_of(s, id);
  const Quat& q = state.pose.q;
  const btTransform t(btQuaternion(q[1], q[2], q[3], q[0]),
                      btVector3(state.pose.p[0], state.pose.p[1], state.pose.p[2]));
  body.setWorldTransform(t);
  body.setInterpolationWorldTransform(t);
  const btVector3 v(state.linear_velocity[0], state.linear_velocity[1], state.linear_velocity[2]);
  const btVector3 w(state.angular_velocity[0], state.angular_velocity[1], state.angular_velocity[2]);
  body.setLinearVelocity(v);
  body.setAngularVelocity(w);
  body.setInterpolationLinearVelocity(v);
  body.setInterpolationAngularVelocity(w);
  body.clearForces();
  body.updateInertiaTensor();  // the world-frame inverse inertia, else the last step's orientation
  s.world->updateSingleAabb(&body);
  forget(s);
}

BodyState TabletopWorld::cube(CubeId id) const {
  const btRigidBody& body = cube_of(*impl_, id);
  const btTransform& t = body.getWorldTransform();
  const btQuaternion q = t.getRotation();
  const btVector3& p = t.getOrigin();
  const btVector3& v = body.getLinearVelocity();
  const btVector3& w = body.getAngularVelocity();
  return {{{p.x(), p.y(), p.z()}, {q.w(), q.x(), q.y(), q.z()}}, {v.x(), v.y(), v.z()}, {w.x(), w.y(), w.z()}};
}

void TabletopWorld::set_drive_targets(std::span<const double> targets) {
  core::check(targets.size() == kPandaDofs, "TabletopWorld::set_drive_targets: needs 9 targets");
  for (int j = 0; j < kPandaDofs; ++j) impl_->drives.target[j] = targets[j];
}

void TabletopWorld::step() {
  Impl& s = *impl_;
  // maxSubSteps = 0: exactly one step of dt, no interpolation.
  s.world->stepSimulation(s.def.dt, 0, s.def.dt);
}

FingerForces TabletopWorld::finger_forces(CubeId id) const {
  const Impl& s = *impl_;
  const btRigidBody& body = cube_of(s, id);
  return {scene::contact_force_on(s, s.robot->getLink(scene::kLeftFinger).m_collider, &body),
          scene::contact_force_on(s, s.robot->getLink(scene::kRightFinger).m_collider, &body)};
}

void TabletopWorld::drive_forces(std::span<double> forces) const {
  core::check(forces.size() == kPandaDofs, "TabletopWorld::drive_forces: needs 9 entries");
  const scene::Drives& d = impl_->drives;
  for (int j = 0; j < kPandaDofs; ++j) {
    // f = G (v* - v') / dt with v' the velocity the step ended with; a saturated drive pushed its cap.
    const double v = impl_->robot->getJointVel(scene::kDofLink[j]);
    forces[j] = d.gain[j] > 0.0 ? d.gain[j] * (d.v_target[j] - v) / impl_->def.dt : d.saturated[j];
  }
}

int TabletopWorld::body_contacts() const { return scene::non_finger_contacts(*impl_); }

void TabletopWorld::link_poses(std::span<Pose> poses) const {
  core::check(poses.size() == kPandaLinks, "TabletopWorld::link_poses: needs 15 poses");
  const Impl& s = *impl_;
  const auto to_pose = [](const btTransform& t) {
    const btQuaternion q = t.getRotation();
    return Pose{{t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z()}, {q.w(), q.x(), q.y(), q.z()}};
  };
  const auto frame = [&](int link) {
    return s.robot->getLink(link).m_cachedWorldTransform * s.inertial[link].inverse();
  };
  const auto offset = [](const btTransform& f, double z) {
    return f * btTransform(btQuaternion::getIdentity(), {0, 0, z});
  };
  poses[0] = to_pose(s.robot->getBaseWorldTransform());
  for (int k = 0; k < 7; ++k) poses[k + 1] = to_pose(frame(k));
  const btTransform hand = frame(scene::kHand);
  poses[static_cast<int>(PandaLink::link8)] = to_pose(offset(frame(6), 0.107));
  poses[static_cast<int>(PandaLink::hand)] = to_pose(hand);
  poses[static_cast<int>(PandaLink::tcp)] = to_pose(offset(hand, 0.1034));
  poses[static_cast<int>(PandaLink::leftfinger)] = to_pose(frame(scene::kLeftFinger));
  poses[static_cast<int>(PandaLink::rightfinger)] = to_pose(frame(scene::kRightFinger));
  poses[static_cast<int>(PandaLink::leftfinger_pad)] = to_pose(offset(frame(scene::kLeftFinger), 0.0455));
  poses[static_cast<int>(PandaLink::rightfinger_pad)] = to_pose(offset(frame(scene::kRightFinger), 0.0455));
}

void TabletopWorld::mass_matrix(std::span<double> mass) {
  core::check(mass.size() == kPandaDofs * kPandaDofs, "TabletopWorld::mass_matrix: needs 81 entries");
  Impl& s = *impl_;
  btMultiBody& mb = *s.robot;
  // dt = 0: the articulated-body pass caches the articulated inertias and moves nothing; unit
  // joint forces through them give the columns of M^-1.
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, s.scratch_r, s.scratch_v, s.scratch_mat, false, false,
                                                          false);
  Eigen::Matrix<double, kPandaDofs, kPandaDofs> inv;
  double force[6 + kPandaDofs] = {}, out[6 + kPandaDofs] = {};
  for (int c = 0; c < kPandaDofs; ++c) {
    force[6 + c] = 1.0;
    mb.calcAccelerationDeltasMultiDof(force, out, s.scratch_r, s.scratch_v);
    force[6 + c] = 0.0;
    for (int r = 0; r < kPandaDofs; ++r) inv(r, c) = out[6 + r];
  }
  const Eigen::Matrix<double, kPandaDofs, kPandaDofs> m = inv.inverse();
  for (int r = 0; r < kPandaDofs; ++r)
    for (int c = 0; c < kPandaDofs; ++c) mass[r * kPandaDofs + c] = m(r, c);
}

}  // namespace mimic::physics::bullet
