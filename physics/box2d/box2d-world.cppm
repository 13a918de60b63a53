module;
#include <cstdint>
#include <memory>
#include <span>
export module mimic.physics.box2d:world;

export namespace mimic::physics::box2d {

/// A 2-D vector (metres, m/s or newtons). Box2D holds float32; values are rounded at the boundary.
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

/// How a World steps (Box2D's definition-struct habit). The defaults are the PointMaze port's.
struct WorldDef {
  Vec2 gravity;                 // m/s^2
  double dt = 0.01;             // seconds per step()
  int velocity_iterations = 8;  // sequential-impulse iterations
  int position_iterations = 3;  // position-correction iterations
  // Off: no contact carries an impulse from one step to the next, so a step is a function of the
  // bodies' positions and velocities alone and a (position, velocity) snapshot is complete.
  bool warm_starting = false;
  // Off: no time-of-impact sub-stepping. Safe while a body moves less than its radius per step.
  bool continuous = false;
};

/// Surface and collision-filter properties of a static shape.
struct SurfaceDef {
  double friction = 0.0;
  double restitution = 0.0;
  std::uint16_t category = 0x0001;  // Box2D filter category bits
  std::uint16_t mask = 0xFFFF;      // categories this shape collides with
};

/// A dynamic circle body.
struct CircleDef {
  Vec2 position;                // m
  Vec2 velocity;                // m/s
  double radius = 0.1;          // m
  double density = 1.0;         // kg/m^2 (mass = density * pi * r^2)
  double linear_damping = 0.0;  // 1/s; Box2D 2.4 applies v <- v / (1 + dt * c) after the force
  double friction = 0.0;
  double restitution = 0.0;
  bool fixed_rotation = true;
  bool allow_sleep = false;  // sleeping would zero slow velocities after 0.5 s
  std::uint16_t category = 0x0002;
  std::uint16_t mask = 0xFFFF;
};

/// A body of one World as {index, generation}; using a removed body's handle is a checked misuse.
struct BodyId {
  std::uint32_t index = 0;
  std::uint32_t generation = 0;  // 0 never names a live body
};

/// Position and linear velocity of a body.
struct BodyState {
  Vec2 position;  // m
  Vec2 velocity;  // m/s
};

/// The value Box2D stores for `x` (nearest float32), widened back to double exactly.
double engine_round(double x);

/// One Box2D world. Movable, not copyable; all b2* objects stay inside the implementation.
class World {
 public:
  /// An empty world stepping as `def` says.
  explicit World(const WorldDef& def = {});
  ~World();
  /// Moves the world; the source becomes empty and may only be destroyed or assigned.
  World(World&& other) noexcept;
  /// Moves the world; the previous contents are destroyed.
  World& operator=(World&& other) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// The definition the world was built with.
  [[nodiscard]] const WorldDef& def() const;
  /// Adds a closed chain of one-sided static edges (at least 3 vertices, no repeats). Shapes
  /// collide on the right of each edge, so list the vertices counter-clockwise around a solid.
  void add_static_loop(std::span<const Vec2> vertices, const SurfaceDef& surface = {});
  /// Adds a static axis-aligned box (Box2D adds its 0.01 m polygon skin around it).
  void add_static_box(Vec2 center, Vec2 half_extents, const SurfaceDef& surface = {});
  /// Adds a dynamic circle and returns its handle.
  BodyId add_circle(const CircleDef& def);
  /// Removes a body and its contacts; its handle becomes stale.
  void remove_body(BodyId id);
  /// True when `id` names a live body of this world.
  [[nodiscard]] bool contains(BodyId id) const;
  /// Mass of a body in kg (float32, as Box2D computed it).
  [[nodiscard]] double mass(BodyId id) const;

  /// Writes position and velocity (rounded to float32). With warm_starting off the contacts a
  /// body keeps carry no state, so the next step depends only on what is written here.
  void set_state(BodyId id, const BodyState& state);
  /// The body's position and velocity.
  [[nodiscard]] BodyState state(BodyId id) const;
  /// Clamps each velocity component to [-limit, limit] (per axis, not the norm).
  void clamp_velocity(BodyId id, double limit);
  /// Adds a force at the centre of mass for the next step only (N).
  void apply_force(BodyId id, Vec2 force);
  /// Advances the world by def().dt.
  void step();
  /// Touching contacts of a body as of the last step (a wall-contact count for tests and info).
  [[nodiscard]] int touching_contacts(BodyId id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::physics::box2d
