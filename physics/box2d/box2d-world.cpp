module;
#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>
module mimic.physics.box2d;
import mimic.core;

namespace mimic::physics::box2d {

namespace {

b2Vec2 to_b2(Vec2 v) { return b2Vec2(static_cast<float>(v.x), static_cast<float>(v.y)); }
Vec2 from_b2(const b2Vec2& v) { return Vec2{static_cast<double>(v.x), static_cast<double>(v.y)}; }

// Every static shape hangs on the one ground body with its surface's friction, restitution and filter.
void add_ground_fixture(b2Body* ground, const b2Shape& shape, const SurfaceDef& surface) {
  b2FixtureDef fd;
  fd.shape = &shape;
  fd.friction = static_cast<float>(surface.friction);
  fd.restitution = static_cast<float>(surface.restitution);
  fd.filter.categoryBits = surface.category;
  fd.filter.maskBits = surface.mask;
  ground->CreateFixture(&fd);
}

}  // namespace

double engine_round(double x) { return static_cast<double>(static_cast<float>(x)); }

struct World::Impl {
  struct Slot {
    b2Body* body = nullptr;
    std::uint32_t generation = 0;
  };

  WorldDef def;
  std::unique_ptr<b2World> world;  // b2World embeds a 100 KB stack allocator: keep it on the heap
  b2Body* ground = nullptr;        // one static body carries every static shape
  std::vector<Slot> slots;
  std::vector<std::uint32_t> free_slots;

  b2Body* body(BodyId id) const {
    core::check(id.index < slots.size() && id.generation != 0 && slots[id.index].generation == id.generation &&
                    slots[id.index].body != nullptr,
                "box2d::World: stale or foreign BodyId");
    return slots[id.index].body;
  }
};

World::World(const WorldDef& def) : impl_(std::make_unique<Impl>()) {
  core::check(def.dt > 0.0 && std::isfinite(def.dt), "box2d::World: dt must be positive");
  core::check(def.velocity_iterations > 0 && def.position_iterations >= 0, "box2d::World: bad iteration counts");
  impl_->def = def;
  impl_->world = std::make_unique<b2World>(to_b2(def.gravity));
  impl_->world->SetWarmStarting(def.warm_starting);
  impl_->world->SetContinuousPhysics(def.continuous);
  impl_->world->SetAllowSleeping(true);  // per body: allow_sleep in CircleDef decides
  b2BodyDef ground_def;
  ground_def.type = b2_staticBody;
  impl_->ground = impl_->world->CreateBody(&ground_def);
}

World::~World() = default;
World::World(World&& other) noexcept = default;
World& World::operator=(World&& other) noexcept = default;

const WorldDef& World::def() const {
  core::check(impl_ != nullptr, "box2d::World: used after move");
  return impl_->def;
}

void World::add_static_loop(std::span<const Vec2> vertices, const SurfaceDef& surface) {
  core::check(impl_ != nullptr, "box2d::World: used after move");
  core::check(vertices.size() >= 3, "add_static_loop: a loop needs at least 3 vertices");
  std::vector<b2Vec2> v(vertices.size());
  for (std::size_t k = 0; k < vertices.size(); ++k) v[k] = to_b2(vertices[k]);
  // Box2D asserts (in debug builds only) that neighbours are further apart than linearSlop;
  // check it here so a degenerate loop is a clear misuse instead of a silent bad contact.
  for (std::size_t k = 0; k < v.size(); ++k) {
    const b2Vec2 d = v[(k + 1) % v.size()] - v[k];
    core::check(d.LengthSquared() > b2_linearSlop * b2_linearSlop, "add_static_loop: vertices too close");
  }
  b2ChainShape chain;
  chain.CreateLoop(v.data(), static_cast<int32>(v.size()));
  add_ground_fixture(impl_->ground, chain, surface);
}

void World::add_static_box(Vec2 center, Vec2 half_extents, const SurfaceDef& surface) {
  core::check(impl_ != nullptr, "box2d::World: used after move");
  core::check(half_extents.x > 0.0 && half_extents.y > 0.0, "add_static_box: half extents must be positive");
  b2PolygonShape box;
  box.SetAsBox(static_cast<float>(half_extents.x), static_cast<float>(half_extents.y), to_b2(center), 0.0f);
  add_ground_fixture(impl_->ground, box, surface);
}

BodyId World::add_circle(const CircleDef& def) {
  core::check(impl_ != nullptr, "box2d::World: used after move");
  core::check(def.radius > 0.0 && def.density > 0.0, "add_circle: radius and density must be positive");
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  bd.position = to_b2(def.position);
  bd.linearVelocity = to_b2(def.velocity);
  bd.linearDamping = static_cast<float>(def.linear_damping);
  bd.fixedRotation = def.fixed_rotation;
  bd.allowSleep = def.allow_sleep;
  b2Body* body = impl_->world->CreateBody(&bd);
  b2CircleShape circle;
  circle.m_radius = static_cast<float>(def.radius);
  b2FixtureDef fd;
  fd.shape = &circle;
  fd.density = static_cast<float>(def.density);
  fd.friction = static_cast<float>(def.friction);
  fd.restitution = static_cast<float>(def.restitution);
  fd.filter.categoryBits = def.category;
  fd.filter.maskBits = def.mask;
  body->CreateFixture(&fd);

  std::uint32_t index;
  if (!impl_->free_slots.empty()) {
    index = impl_->free_slots.back();
    impl_->free_slots.pop_back();
  } else {
    index = static_cast<std::uint32_t>(impl_->slots.size());
    impl_->slots.push_back({});
  }
  Impl::Slot& slot = impl_->slots[index];
  slot.body = body;
  slot.generation += 1;
  if (slot.generation == 0) slot.generation = 1;  // wrapped: 0 must stay the null generation
  return BodyId{index, slot.generation};
}

void World::remove_body(BodyId id) {
  b2Body* body = impl_->body(id);
  impl_->world->DestroyBody(body);
  impl_->slots[id.index].body = nullptr;
  impl_->slots[id.index].generation += 1;  // every copy of `id` is now stale
  impl_->free_slots.push_back(id.index);
}

bool World::contains(BodyId id) const {
  return impl_ != nullptr && id.index < impl_->slots.size() && id.generation != 0 &&
         impl_->slots[id.index].generation == id.generation && impl_->slots[id.index].body != nullptr;
}

double World::mass(BodyId id) const { return static_cast<double>(impl_->body(id)->GetMass()); }

void World::set_state(BodyId id, const BodyState& state) {
  b2Body* body = impl_->body(id);
  // SetTransform also resets the sweep and moves the broad-phase proxy; with the proxy still
  // inside its fattened box this costs a containment test, so doing it every step is cheap.
  body->SetTransform(to_b2(state.position), 0.0f);
  body->SetLinearVelocity(to_b2(state.velocity));
}

BodyState World::state(BodyId id) const {
  const b2Body* body = impl_->body(id);
  return BodyState{from_b2(body->GetPosition()), from_b2(body->GetLinearVelocity())};
}

void World::clamp_velocity(BodyId id, double limit) {
  b2Body* body = impl_->body(id);
  const float l = static_cast<float>(limit);
  const b2Vec2 v = body->GetLinearVelocity();
  body->SetLinearVelocity(b2Vec2(std::clamp(v.x, -l, l), std::clamp(v.y, -l, l)));
}

void World::apply_force(BodyId id, Vec2 force) { impl_->body(id)->ApplyForceToCenter(to_b2(force), true); }

void World::step() {
  core::check(impl_ != nullptr, "box2d::World: used after move");
  impl_->world->Step(static_cast<float>(impl_->def.dt), impl_->def.velocity_iterations, impl_->def.position_iterations);
}

int World::touching_contacts(BodyId id) const {
  const b2Body* body = impl_->body(id);
  int n = 0;
  for (const b2ContactEdge* e = body->GetContactList(); e != nullptr; e = e->next) {
    if (e->contact->IsTouching()) ++n;
  }
  return n;
}

}  // namespace mimic::physics::box2d
