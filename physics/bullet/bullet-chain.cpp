module;
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <LinearMath/btAlignedObjectArray.h>

#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <utility>
#include <vector>
module mimic.physics.bullet;
import mimic.core;

namespace mimic::physics::bullet {
namespace {

btVector3 to_bt(const std::array<double, 3>& v) { return btVector3(v[0], v[1], v[2]); }

// In-place Gauss-Jordan inverse with partial pivoting of an n x n row-major matrix (n <= kMaxDofs).
void invert_small(int n, std::span<const double> a, std::span<double> inv) {
  double m[kMaxDofs][2 * kMaxDofs];
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      m[r][c] = a[r * n + c];
      m[r][n + c] = (r == c) ? 1.0 : 0.0;
    }
  for (int col = 0; col < n; ++col) {
    int piv = col;
    for (int r = col + 1; r < n; ++r)
      if (std::abs(m[r][col]) > std::abs(m[piv][col])) piv = r;
    if (piv != col)
      for (int c = 0; c < 2 * n; ++c) std::swap(m[piv][c], m[col][c]);
    const double d = 1.0 / m[col][col];
    for (int c = 0; c < 2 * n; ++c) m[col][c] *= d;
    for (int r = 0; r < n; ++r) {
      if (r == col) continue;
      const double f = m[r][col];
      if (f == 0.0) continue;
      for (int c = 0; c < 2 * n; ++c) m[r][c] -= f * m[col][c];
    }
  }
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) inv[r * n + c] = m[r][n + c];
}

}  // namespace

Body combine(const Body& a, const Body& b) {
  Body out;
  out.mass = a.mass + b.mass;
  core::check(out.mass > 0.0, "combine: total mass must be positive");
  for (int k = 0; k < 3; ++k) out.com[k] = (a.mass * a.com[k] + b.mass * b.com[k]) / out.mass;
  // Full inertia tensor about the combined COM: I_body + m (|d|^2 E - d d^T) for each part.
  double tensor[3][3] = {};
  for (const Body* part : {&a, &b}) {
    double d[3];
    for (int k = 0; k < 3; ++k) d[k] = part->com[k] - out.com[k];
    const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    for (int r = 0; r < 3; ++r) {
      tensor[r][r] += part->inertia[r];
      for (int c = 0; c < 3; ++c) tensor[r][c] += part->mass * ((r == c ? d2 : 0.0) - d[r] * d[c]);
    }
  }
  const double scale = tensor[0][0] + tensor[1][1] + tensor[2][2];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (r != c)
        core::check(std::abs(tensor[r][c]) <= 1e-14 * scale, "combine: result is not diagonal in the link frame");
  for (int k = 0; k < 3; ++k) out.inertia[k] = tensor[k][k];
  return out;
}

struct Chain::Impl {
  std::unique_ptr<btMultiBody> body;
  int n = 0;
  std::vector<std::array<double, 3>> com;  // (n) each link's COM from its joint: Bullet's link frames sit at the COM
  // Bullet's scratch space, kept between calls so no evaluation allocates after the first.
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  btAlignedObjectArray<btScalar> delta_r;
  btAlignedObjectArray<btVector3> delta_v;
  double distal_mass = 0.0;  // M[n-1][n-1], constant for a serial chain (0 = not yet known)
};

Chain::Chain(const ChainDesc& desc) : impl_(std::make_unique<Impl>()) {
  const int n = static_cast<int>(desc.links.size());
  core::check(n > 0 && n <= kMaxDofs, "Chain: needs 1..kMaxDofs links");
  Impl& s = *impl_;
  s.n = n;
  s.body = std::make_unique<btMultiBody>(n, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true, /*canSleep=*/false);
  btMultiBody& mb = *s.body;
  const btQuaternion identity(0, 0, 0, 1);
  std::array<double, 3> parent_com{0.0, 0.0, 0.0};  // the base's COM is its origin
  for (int k = 0; k < n; ++k) {
    const LinkDesc& link = desc.links[k];
    core::check(link.body.mass > 0.0, "Chain: every link needs a positive mass");
    const btVector3 axis = to_bt(link.axis);
    core::check(std::abs(axis.length() - 1.0) < 1e-12, "Chain: joint axes must be unit vectors");
    // Bullet measures the pivot from the parent's COM and the COM from the pivot.
    const btVector3 parent_com_to_pivot(link.offset[0] - parent_com[0], link.offset[1] - parent_com[1],
                                        link.offset[2] - parent_com[2]);
    const btVector3 pivot_to_com = to_bt(link.body.com);
    const btVector3 inertia = to_bt(link.body.inertia);
    if (link.joint == JointType::revolute)
      mb.setupRevolute(k, link.body.mass, inertia, k - 1, identity, axis, parent_com_to_pivot, pivot_to_com, true);
    else
      mb.setupPrismatic(k, link.body.mass, inertia, k - 1, identity, axis, parent_com_to_pivot, pivot_to_com, true);
    s.com.push_back(link.body.com);
    parent_com = link.body.com;
  }
  mb.finalizeMultiDof();
  // btMultiBody's defaults are tuned for games: body damping 0.04 (not joint damping) and a
  // coordinate-velocity cap of 100 rad/s. Both would distort MuJoCo's dynamics.
  mb.setLinearDamping(0.0);
  mb.setAngularDamping(0.0);
  mb.setMaxCoordinateVelocity(1e300);
  mb.setUseGyroTerm(true);
  mb.setCanSleep(false);
  // Gravity as a constant external force at each COM; nothing ever clears it, since no
  // dynamics world steps this body.
  for (int k = 0; k < n; ++k) mb.getLink(k).m_appliedForce = to_bt(desc.gravity) * desc.links[k].body.mass;
  const double zeros[kMaxDofs] = {};
  set_state(std::span<const double>(zeros, n), std::span<const double>(zeros, n));
  // The distal diagonal entry of M, from Bullet's full solve at q = 0 (it never changes).
  double mass[kMaxDofs * kMaxDofs], bias[kMaxDofs];
  mass_and_bias(std::span<double>(mass, n * n), std::span<double>(bias, n));
  s.distal_mass = mass[n * n - 1];
}

Chain::~Chain() = default;
Chain::Chain(Chain&&) noexcept = default;
Chain& Chain::operator=(Chain&&) noexcept = default;

int Chain::dofs() const { return impl_->n; }

void Chain::set_state(std::span<const double> q, std::span<const double> qd) {
  Impl& s = *impl_;
  btMultiBody& mb = *s.body;
  for (int k = 0; k < s.n; ++k) {
    mb.setJointPos(k, q[k]);
    mb.setJointVel(k, qd[k]);
  }
}

void Chain::set_positions(std::span<const double> q) {
  Impl& s = *impl_;
  btMultiBody& mb = *s.body;
  for (int k = 0; k < s.n; ++k) {
    mb.setJointPos(k, q[k]);
    mb.setJointVel(k, 0.0);
  }
}

void Chain::forward_dynamics(std::span<const double> tau, std::span<double> qdd) {
  Impl& s = *impl_;
  btMultiBody& mb = *s.body;
  const int n = s.n;
  for (int k = 0; k < n; ++k) mb.getLink(k).m_jointTorque[0] = tau[k];
  // dt = 0: the ABA writes q'' into scratch_r[n + 6 ...] and leaves the velocities alone.
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, s.scratch_r, s.scratch_v, s.scratch_m, false, false,
                                                          false);
  for (int k = 0; k < n; ++k) qdd[k] = s.scratch_r[n + 6 + k];
}

void Chain::inverse_mass(std::span<double> inv_mass) {
  Impl& s = *impl_;
  btMultiBody& mb = *s.body;
  const int n = s.n;
  // Unit joint forces through the cached factorisation give the columns of M^-1.
  double force[6 + kMaxDofs] = {};
  double out[6 + kMaxDofs] = {};
  // Two joints: M11 is q-independent (the distal body's inertia about its own axis, in its own
  // frame), so with x = M^-1 symmetric, x11 = 1/M11 + x01^2 / x00 and one solve suffices.
  const int solves = (n == 2 && s.distal_mass > 0.0) ? 1 : n;
  for (int c = 0; c < solves; ++c) {
    force[6 + c] = 1.0;
    mb.calcAccelerationDeltasMultiDof(force, out, s.delta_r, s.delta_v);
    force[6 + c] = 0.0;
    for (int r = 0; r < n; ++r) inv_mass[r * n + c] = out[6 + r];
  }
  if (solves == 1) {
    inv_mass[1] = inv_mass[2];
    inv_mass[3] = 1.0 / s.distal_mass + inv_mass[2] * inv_mass[2] / inv_mass[0];
  }
}

void Chain::inverse_mass_and_free_acceleration(std::span<double> inv_mass, std::span<double> free_acc) {
  const double zeros[kMaxDofs] = {};
  forward_dynamics(std::span<const double>(zeros, impl_->n), free_acc);
  inverse_mass(inv_mass);
}

void Chain::mass_and_bias(std::span<double> mass, std::span<double> bias) {
  const int n = impl_->n;
  double inv[kMaxDofs * kMaxDofs];
  double acc[kMaxDofs];
  inverse_mass_and_free_acceleration(std::span<double>(inv, n * n), std::span<double>(acc, n));
  invert_small(n, std::span<const double>(inv, n * n), mass);
  for (int r = 0; r < n; ++r) {
    double sum = 0.0;
    for (int c = 0; c < n; ++c) sum += mass[r * n + c] * acc[c];
    bias[r] = -sum;
  }
}

std::array<double, 3> Chain::point_world(int link, const std::array<double, 3>& point) const {
  const Impl& s = *impl_;
  core::check(link >= 0 && link < s.n, "point_world: link index out of range");
  const std::array<double, 3>& com = s.com[link];
  const btVector3 p = s.body->localPosToWorld(link, btVector3(point[0] - com[0], point[1] - com[1], point[2] - com[2]));
  return {p.x(), p.y(), p.z()};
}

}  // namespace mimic::physics::bullet
