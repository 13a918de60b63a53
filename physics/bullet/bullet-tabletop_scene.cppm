module;
#include <BulletCollision/BroadphaseCollision/btSimpleBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btCollisionShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <LinearMath/btAlignedObjectArray.h>
#include <LinearMath/btTransform.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>
// Internal partition: the Bullet objects behind a TabletopWorld and the helpers of its
// implementation units (robot construction, materials, contact queries). Nothing here is
// exported; the bt* types stay inside mimic.physics.bullet.
module mimic.physics.bullet:tabletop_scene;
import :pose;
import :panda;
import :tabletop;

namespace mimic::physics::bullet::scene {

/// Bullet's link indices: arm links 1..7 are 0..6, the hand (fixed to link7) 7, fingers 8 and 9.
inline constexpr int kLinks = 10;
inline constexpr int kHand = 7;
inline constexpr int kLeftFinger = 8;
inline constexpr int kRightFinger = 9;
/// The Bullet link of each of the 9 active joints (ManiSkill's qpos order).
inline constexpr std::array<int, kPandaDofs> kDofLink{0, 1, 2, 3, 4, 5, 6, kLeftFinger, kRightFinger};

/// Collision filter groups: the robot touches the table and cubes, never itself.
inline constexpr int kRobotGroup = 1 << 6;
inline constexpr int kTableGroup = 1 << 7;
inline constexpr int kCubeGroup = 1 << 8;

struct Scene;

/// The joint drives as PhysX solves them: per joint the backward-Euler spring-damper
///   f = k (q* - q - dt v') - d v',  v' = end-of-step velocity, |f| <= limit,
/// solved implicitly together with the contacts. Eliminating f gives (M + G) v' = M v + G v*
/// + contact impulses with G = dt (k dt + d) on every unsaturated joint and v* = k (q* - q) /
/// (k dt + d): the drives act like extra joint-space inertia (an armature). So each step the
/// world first moves the joints to the free implicit solution, and the solver then answers every
/// robot constraint row with the response (M + G)^-1 instead of Bullet's M^-1. Gauss-Seidel on
/// the soft drive rows instead would converge by ~1 % per sweep on the 15 g fingers.
struct Drives {
  std::array<double, kPandaDofs> target{};                 // q* (rad or m)
  std::array<double, kPandaDofs> gain{};                   // G_j = dt (k dt + d); 0 while saturated
  std::array<double, kPandaDofs> v_target{};               // v*_j = k (q* - q) / (k dt + d)
  std::array<double, kPandaDofs> saturated{};              // the capped force (+-limit) of a saturated joint, else 0
  std::array<double, kPandaDofs * kPandaDofs> response{};  // (M + G)^-1, row-major, this step
};

/// A dynamics world whose gravity skips the multibody (ManiSkill disables gravity on every robot
/// link: balance_passive_force) and whose constraint solve starts from the drives' free
/// implicit solution.
class RobotWithoutGravityWorld final : public btMultiBodyDynamicsWorld {
 public:
  RobotWithoutGravityWorld(Scene& scene, btDispatcher* dispatcher, btBroadphaseInterface* broadphase,
                           btMultiBodyConstraintSolver* solver, btCollisionConfiguration* config)
      : btMultiBodyDynamicsWorld(dispatcher, broadphase, solver, config), scene_(scene) {}
  void applyGravity() override { btDiscreteDynamicsWorld::applyGravity(); }
  void solveConstraints(btContactSolverInfo& info) override;

 private:
  Scene& scene_;
};

/// Bullet's multibody solver with every robot row's response replaced by (M + G)^-1 (Drives).
class ImplicitDriveSolver final : public btMultiBodyConstraintSolver {
 public:
  explicit ImplicitDriveSolver(Scene& scene) : scene_(scene) {}

 protected:
  btScalar solveGroupCacheFriendlySetup(btCollisionObject** bodies, int n_bodies, btPersistentManifold** manifolds,
                                        int n_manifolds, btTypedConstraint** constraints, int n_constraints,
                                        const btContactSolverInfo& info, btIDebugDraw* draw) override;

 private:
  void patch(btMultiBodyConstraintArray& rows, double relaxation);
  Scene& scene_;
};

/// Everything a TabletopWorld owns.
struct Scene {
  TabletopDef def;
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btSimpleBroadphase> broadphase;
  std::unique_ptr<ImplicitDriveSolver> solver;
  std::unique_ptr<RobotWithoutGravityWorld> world;
  std::unique_ptr<btMultiBody> robot;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;  // every shape, compound children included
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> limits;  // one joint limit per active joint
  Drives drives;
  std::array<btTransform, kLinks> inertial;  // each link's COM frame in its URDF frame
  std::unique_ptr<btCollisionObject> table;
  std::vector<std::unique_ptr<btRigidBody>> cubes;
  std::uint32_t generation = 0;  // this world's handle generation
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_mat;
};

/// The drives' free implicit solution of this step (after the external forces): writes
/// s.drives (gains, saturation, response) and moves the joint velocities to it.
void drive_step(Scene& s);
/// Builds the Panda multibody, its colliders and limits into `s` (s.world exists).
void build_robot(Scene& s);
/// Tags `object` with PhysX's material (friction, torsional patch radius) for the average combine.
void set_material(btCollisionObject& object, double friction, double patch_radius);
/// Installs the average-friction combine for tagged objects (once per process; untagged objects
/// keep Bullet's product rule).
void install_material_combiners();
/// Forgets every contact (pairs and manifolds) so the next step starts from the bodies alone.
void clear_contacts(Scene& s);
/// Sum over the last step's manifolds between `finger` and `body` of the impulse on the finger / dt.
Vec3 contact_force_on(const Scene& s, const btCollisionObject* finger, const btCollisionObject* body);
/// Contact points with non-positive distance between robot colliders other than the fingers and anything.
int non_finger_contacts(const Scene& s);

}  // namespace mimic::physics::bullet::scene
