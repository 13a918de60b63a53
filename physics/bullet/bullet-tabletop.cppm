module;
#include <array>
#include <cstdint>
#include <memory>
#include <span>
export module mimic.physics.bullet:tabletop;
import :pose;
import :panda;

export namespace mimic::physics::bullet {

/// How a TabletopWorld is built and stepped. Defaults are ManiSkill 3.0.1's scene
/// (docs/manipulation.md Part A §1–3, Part C §2): SAPIEN materials, PhysX damping, the Panda's drives.
struct TabletopDef {
  double dt = 0.01;                  // s per step() (ManiSkill's sim_freq 100 Hz)
  int solver_iterations = 30;        // PGS sweeps (PhysX runs 15 TGS position iterations)
  double gravity = -9.81;            // m/s^2 along world z; the robot's links ignore it
  double link_damping = 0.05;        // PhysX linear and angular damping of every robot link
  double drive_stiffness = 1000.0;   // every joint drive (N/m, N m/rad)
  double drive_damping = 100.0;      // N s/m, N m s/rad
  double drive_force_limit = 100.0;  // |drive force| cap, N or N m
  double friction = 0.3;             // table, cube and robot links (static = dynamic, SAPIEN's default)
  double finger_friction = 2.0;      // panda_leftfinger / panda_rightfinger material
  // PhysX's torsional patch radius of the finger material (patch_radius = min_patch_radius = 0.1).
  // Bullet's stand-in: spinning friction = radius x the pair's friction, per contact point.
  double finger_patch_radius = 0.1;
};

/// A free cube on the table.
struct CubeDef {
  double half_size = 0.02;        // m
  double density = 1000.0;        // kg/m^3 (SAPIEN's default; 0.04 m edge -> 0.064 kg)
  double angular_damping = 0.05;  // PhysX default (linear damping 0)
};

/// A cube of one TabletopWorld as {index, generation}; a handle from another world is a checked misuse.
struct CubeId {
  std::uint32_t index = 0;
  std::uint32_t generation = 0;  // 0 never names a cube
};

/// Pose and velocities of a free rigid body (world frame).
struct BodyState {
  Pose pose;
  Vec3 linear_velocity{0.0, 0.0, 0.0};   // m/s of the centre of mass
  Vec3 angular_velocity{0.0, 0.0, 0.0};  // rad/s
};

/// Net contact force one finger link received from a body during the last step (N, world).
struct FingerForces {
  Vec3 left{0.0, 0.0, 0.0};
  Vec3 right{0.0, 0.0, 0.0};
};

/// ManiSkill's tabletop scene on Bullet: the Franka Panda as a fixed-base btMultiBody (link0 at
/// kPandaBaseWorld; seven revolute joints, the hand fixed to link7, two independent prismatic
/// fingers) built from panda_v2.urdf's kinematic and inertial numbers, the static table (top at
/// z = 0) and free cubes. Contacts use PhysX's average friction combine; gravity acts on the cubes
/// only; every joint has a joint limit and an implicit PD drive (spring-damper solved inside the
/// contact solver, so it is stable at dt = 0.01 and pushes with the spring force, not the cap,
/// against an obstacle). Collision: exact finger boxes, a hand box, capsule links, no self-collision.
///
/// The world is a cache, not state: set_robot/set_cube clear every contact, so a sequence of steps
/// from a written state depends on that state alone. Movable, not copyable, not thread-safe.
class TabletopWorld {
 public:
  /// Builds the robot and the table (allocates; nothing else does after the first step).
  explicit TabletopWorld(const TabletopDef& def = {});
  ~TabletopWorld();
  /// Moves the world.
  TabletopWorld(TabletopWorld&& other) noexcept;
  /// Moves the world.
  TabletopWorld& operator=(TabletopWorld&& other) noexcept;
  TabletopWorld(const TabletopWorld&) = delete;
  TabletopWorld& operator=(const TabletopWorld&) = delete;

  /// The definition the world was built with.
  [[nodiscard]] const TabletopDef& def() const;
  /// Adds a cube (initially at the world origin, at rest) and returns its handle.
  CubeId add_cube(const CubeDef& def = {});
  /// Mass of a cube in kg.
  [[nodiscard]] double cube_mass(CubeId id) const;

  /// Writes the robot's joint positions and velocities (kPandaDofs each, ManiSkill's order), zeros
  /// the drive forces and forgets every contact.
  void set_robot(std::span<const double> qpos, std::span<const double> qvel);
  /// Reads the robot's joint positions and velocities (kPandaDofs each).
  void robot(std::span<double> qpos, std::span<double> qvel) const;
  /// Writes a cube's pose and velocities and forgets every contact.
  void set_cube(CubeId id, const BodyState& state);
  /// A cube's pose and velocities.
  [[nodiscard]] BodyState cube(CubeId id) const;
  /// Sets the drive targets (kPandaDofs, rad or m) held until changed; they are not clipped to
  /// the joint limits (ManiSkill's pd_joint_pos does not clip either).
  void set_drive_targets(std::span<const double> targets);
  /// Advances the world by def().dt.
  void step();

  /// The force each finger link received from cube `id` during the last step (contact impulses
  /// of that step, normal and friction, over dt), as ManiSkill's get_pairwise_contact_forces.
  [[nodiscard]] FingerForces finger_forces(CubeId id) const;
  /// The drive forces of the last step (kPandaDofs, N or N m; positive along the joint axis).
  void drive_forces(std::span<double> forces) const;
  /// Number of contact points between any robot link other than the finger tips and cube `id`
  /// or the table in the last step (what should stay 0 in these tasks).
  [[nodiscard]] int body_contacts() const;
  /// World poses of the 15 URDF link frames from Bullet's own link transforms (cross-check of
  /// the multibody's inertial frames against panda_link_poses).
  void link_poses(std::span<Pose> poses) const;
  /// The joint-space inertia matrix M(q) (kPandaDofs x kPandaDofs, row-major) of the multibody
  /// at the current joint positions (velocities are left untouched).
  void mass_matrix(std::span<double> mass);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::physics::bullet
