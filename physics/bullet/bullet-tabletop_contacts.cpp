module;
#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <BulletCollision/BroadphaseCollision/btSimpleBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <mutex>
module mimic.physics.bullet;
import :tabletop_scene;

namespace mimic::physics::bullet::scene {
namespace {

// A collision object carries PhysX's material in Bullet's fields: getFriction() is the PhysX
// friction (static = dynamic), getSpinningFriction() the torsional patch radius, and
// getUserIndex3() == kTag marks it as combined PhysX's way.
constexpr int kTag = 0x6d696d;  // "mim"

bool tagged(const btCollisionObject* a, const btCollisionObject* b) {
  return a->getUserIndex3() == kTag && b->getUserIndex3() == kTag;
}

// PhysX's default combine mode is the average (Bullet's is the product).
btScalar combined_friction(const btCollisionObject* a, const btCollisionObject* b) {
  if (!tagged(a, b)) return btManifoldResult::calculateCombinedFriction(a, b);
  return 0.5 * (a->getFriction() + b->getFriction());
}

// Torsional friction: a torque limit of (patch radius x friction) per unit normal force, the
// order of magnitude of PhysX's patch model (its exact law was not matched); 0 unless one side
// has a patch (the fingers).
btScalar combined_spinning(const btCollisionObject* a, const btCollisionObject* b) {
  if (!tagged(a, b)) return btManifoldResult::calculateCombinedSpinningFriction(a, b);
  return std::max(a->getSpinningFriction(), b->getSpinningFriction()) * combined_friction(a, b);
}

bool is_finger(const btCollisionObject* o) {
  const auto* c = btMultiBodyLinkCollider::upcast(o);
  return c != nullptr && (c->m_link == kLeftFinger || c->m_link == kRightFinger);
}

}  // namespace

void set_material(btCollisionObject& object, double friction, double patch_radius) {
  object.setFriction(friction);
  object.setRollingFriction(0.0);
  object.setSpinningFriction(patch_radius);
  object.setRestitution(0.0);
  object.setUserIndex3(kTag);
}

void install_material_combiners() {
  // Bullet keeps these as process-wide hooks; untagged objects (other users of Bullet in the
  // process) still get the product rule.
  static std::once_flag once;
  std::call_once(once, [] {
    gCalculateCombinedFrictionCallback = &combined_friction;
    gCalculateCombinedSpinningFrictionCallback = &combined_spinning;
  });
}

void clear_contacts(Scene& s) {
  btOverlappingPairCache* pairs = s.broadphase->getOverlappingPairCache();
  btCollisionObjectArray& objects = s.world->getCollisionObjectArray();
  for (int k = 0; k < objects.size(); ++k) {
    if (btBroadphaseProxy* proxy = objects[k]->getBroadphaseHandle())
      pairs->removeOverlappingPairsContainingProxy(proxy, s.dispatcher.get());
  }
}

Vec3 contact_force_on(const Scene& s, const btCollisionObject* finger, const btCollisionObject* body) {
  btVector3 impulse(0, 0, 0);
  const int n = s.dispatcher->getNumManifolds();
  for (int m = 0; m < n; ++m) {
    const btPersistentManifold* manifold = s.dispatcher->getInternalManifoldPointer()[m];
    const bool finger_is_a = manifold->getBody0() == finger && manifold->getBody1() == body;
    const bool finger_is_b = manifold->getBody1() == finger && manifold->getBody0() == body;
    if (!finger_is_a && !finger_is_b) continue;
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      const btManifoldPoint& p = manifold->getContactPoint(k);
      // m_normalWorldOnB points from B to A: these are the impulses applied to A.
      btVector3 on_a = p.m_normalWorldOnB * p.m_appliedImpulse + p.m_lateralFrictionDir1 * p.m_appliedImpulseLateral1 +
                       p.m_lateralFrictionDir2 * p.m_appliedImpulseLateral2;
      impulse += finger_is_a ? on_a : -on_a;
    }
  }
  const double inv_dt = 1.0 / s.def.dt;
  return {impulse.x() * inv_dt, impulse.y() * inv_dt, impulse.z() * inv_dt};
}

int non_finger_contacts(const Scene& s) {
  int count = 0;
  const int n = s.dispatcher->getNumManifolds();
  for (int m = 0; m < n; ++m) {
    const btPersistentManifold* manifold = s.dispatcher->getInternalManifoldPointer()[m];
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const bool robot_a = btMultiBodyLinkCollider::upcast(a) != nullptr && !is_finger(a);
    const bool robot_b = btMultiBodyLinkCollider::upcast(b) != nullptr && !is_finger(b);
    if (!robot_a && !robot_b) continue;
    for (int k = 0; k < manifold->getNumContacts(); ++k)
      if (manifold->getContactPoint(k).getDistance() <= 0.0) ++count;
  }
  return count;
}

}  // namespace mimic::physics::bullet::scene
