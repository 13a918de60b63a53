module;
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>
export module mimic.physics.bullet:chain;

export namespace mimic::physics::bullet {

/// Largest number of degrees of freedom a Chain supports (scratch arrays are fixed-size).
inline constexpr int kMaxDofs = 8;

/// The joint connecting a link to its parent (one degree of freedom each).
enum class JointType : std::uint8_t { revolute, prismatic };

/// Mass properties of a rigid body, in its link frame (origin at the link's joint).
struct Body {
  double mass = 0.0;                // kg
  std::array<double, 3> com{};      // (3) centre of mass from the joint, link frame
  std::array<double, 3> inertia{};  // (3) principal moments at the COM along the link axes
};

/// Two bodies rigidly fixed in one link frame merged into one (parallel-axis theorem). Aborts
/// unless the result is diagonal in the link frame (Bullet stores principal moments only).
Body combine(const Body& a, const Body& b);

/// One link of a serial chain: link k hangs from link k-1, link 0 from the fixed base.
struct LinkDesc {
  JointType joint = JointType::revolute;
  std::array<double, 3> axis{0.0, 0.0, 1.0};  // (3) unit joint axis, parent frame (= link frame at q = 0)
  std::array<double, 3> offset{};             // (3) parent's joint origin to this joint, parent frame
  Body body;                                  // mass properties in this link's frame
};

/// A fixed-base serial chain and the gravity acting on it.
struct ChainDesc {
  std::vector<LinkDesc> links;                     // (n_links) base to tip
  std::array<double, 3> gravity{0.0, 0.0, -9.81};  // (3) m/s^2, world frame
};

/// A fixed-base btMultiBody built once from a ChainDesc. Bullet's body damping (0.04 by default)
/// is zeroed and its coordinate-velocity cap (100) lifted, so the dynamics are the plain rigid
/// body equations M(q) q'' + c(q, q') = tau. Not thread-safe: the multibody caches the state.
class Chain {
 public:
  /// Builds the multibody; aborts on an empty chain or more than kMaxDofs links.
  explicit Chain(const ChainDesc& desc);
  /// Releases the multibody.
  ~Chain();
  /// Moves the handle (the multibody stays where it is).
  Chain(Chain&&) noexcept;
  /// Moves the handle.
  Chain& operator=(Chain&&) noexcept;
  /// Not copyable: one multibody per handle.
  Chain(const Chain&) = delete;
  /// Not copyable.
  Chain& operator=(const Chain&) = delete;

  /// Number of joints (= degrees of freedom).
  [[nodiscard]] int dofs() const;
  /// Sets the joint positions and velocities that the next queries evaluate at.
  void set_state(std::span<const double> q, std::span<const double> qd);
  /// Sets the joint positions only (kinematic queries); velocities are zeroed.
  void set_positions(std::span<const double> q);
  /// Bullet's articulated-body algorithm at the current state with joint torques `tau`
  /// (dofs): writes q'' = M^-1 (tau - c) (dofs), gravity included. Also caches the
  /// articulated inertias that inverse_mass() reuses.
  void forward_dynamics(std::span<const double> tau, std::span<double> qdd);
  /// M^-1 (dofs x dofs, row-major) from unit joint forces through the factorisation cached by
  /// the last forward_dynamics call (the state must not have changed since).
  void inverse_mass(std::span<double> inv_mass);
  /// Bullet's articulated-body algorithm at the current state: the inverse mass matrix
  /// (dofs x dofs, row-major, from unit joint forces) and the zero-torque acceleration
  /// a0 = -M^-1 c (dofs), gravity included.
  void inverse_mass_and_free_acceleration(std::span<double> inv_mass, std::span<double> free_acc);
  /// M(q) (dofs x dofs, row-major) and the bias forces c(q, q') (dofs) at the current state,
  /// so that M q'' + c = tau; derived from inverse_mass_and_free_acceleration.
  void mass_and_bias(std::span<double> mass, std::span<double> bias);
  /// World position of `point` (link frame, from the joint) of link `link` at the current
  /// positions: Bullet's cached link transforms, i.e. those of the last set_state/set_positions.
  [[nodiscard]] std::array<double, 3> point_world(int link, const std::array<double, 3>& point) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::physics::bullet
