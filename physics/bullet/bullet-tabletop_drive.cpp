module;
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodySolverConstraint.h>
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
module mimic.physics.bullet;
import :tabletop_scene;

namespace mimic::physics::bullet::scene {
namespace {

constexpr int kN = kPandaDofs;
constexpr int kRow = 6 + kN;  // a multibody Jacobian row: 6 base entries (fixed: zero response), 9 joints
using Mat = Eigen::Matrix<double, kN, kN>;
using Vec = Eigen::Matrix<double, kN, 1>;

// M^-1 from the articulated inertias that this step's external-force pass has just computed.
Mat inverse_mass(Scene& s) {
  Mat minv;
  double force[kRow] = {}, out[kRow] = {};
  for (int c = 0; c < kN; ++c) {
    force[6 + c] = 1.0;
    s.robot->calcAccelerationDeltasMultiDof(force, out, s.scratch_r, s.scratch_v);
    force[6 + c] = 0.0;
    for (int r = 0; r < kN; ++r) minv(r, c) = out[6 + r];
  }
  return 0.5 * (minv + minv.transpose());
}

}  // namespace

void drive_step(Scene& s) {
  const TabletopDef& def = s.def;
  const double dt = def.dt, k = def.drive_stiffness, d = def.drive_damping, cap = def.drive_force_limit * dt;
  const Mat m = inverse_mass(s).inverse();
  Vec v, q, vt, gain, fixed = Vec::Zero(), lock_v = Vec::Zero();
  std::array<int, kN> locked{};  // 0 free, +1 held on its upper limit, -1 on its lower limit
  Drives& dr = s.drives;
  for (int j = 0; j < kN; ++j) {
    const int link = kDofLink[j];
    v[j] = s.robot->getJointVel(link);
    q[j] = s.robot->getJointPos(link);
    vt[j] = k * (dr.target[j] - q[j]) / (k * dt + d);
    gain[j] = dt * (k * dt + d);
    dr.saturated[j] = 0.0;
  }
  // (M + G) v' = M v + G v* + capped impulses, with an active set per joint, one change per pass:
  // * a joint whose implicit force would exceed the cap pushes with the cap instead and leaves G
  //   (the one furthest over first: the others' excess may only be the reaction to its uncapped
  //   force; a joint driven far beyond its reach would otherwise drag every coupled joint along);
  // * a joint the step would carry past a limit ends the step on it, v' = (bound - q) / dt, held
  //   by whatever joint impulse that takes, released when that impulse would pull (Bullet's limit
  //   rows only start once a joint is past its limit, which lets a saturated drive, e.g. a 15 g
  //   finger pushed with 100 N, run 0.4 m through it in one step; PhysX stops it at the limit).
  Eigen::LLT<Mat> llt;
  Vec vn, rhs;
  Mat aug;
  for (int pass = 0; pass <= 3 * kN; ++pass) {
    Mat full = m;
    full.diagonal() += gain;
    rhs = m * v + gain.cwiseProduct(vt) + fixed;
    aug = full;
    Vec b = rhs;
    for (int j = 0; j < kN; ++j) {  // eliminate the held joints symmetrically
      if (!locked[j]) continue;
      b -= full.col(j) * lock_v[j];
      aug.row(j).setZero();
      aug.col(j).setZero();
      aug(j, j) = 1.0;
    }
    for (int j = 0; j < kN; ++j)
      if (locked[j]) b[j] = lock_v[j];
    llt.compute(aug);
    vn = llt.solve(b);
    int worst = -1;
    double worst_impulse = 0.0;
    for (int j = 0; j < kN; ++j) {
      const double impulse = gain[j] * (vt[j] - vn[j]);
      if (gain[j] > 0.0 && std::abs(impulse) > cap && std::abs(impulse) > std::abs(worst_impulse)) {
        worst = j;
        worst_impulse = impulse;
      }
    }
    if (worst >= 0) {
      fixed[worst] = std::copysign(cap, worst_impulse);
      dr.saturated[worst] = fixed[worst] / dt;
      gain[worst] = 0.0;
      continue;
    }
    int lock = -1;
    double deepest = 0.0;
    for (int j = 0; j < kN; ++j) {
      if (locked[j]) continue;
      const double next = q[j] + dt * vn[j];
      const double over = std::max(next - kPandaUpper[j], kPandaLower[j] - next);
      if (over > deepest) {
        deepest = over;
        lock = j;
      }
    }
    if (lock >= 0) {
      locked[lock] = q[lock] + dt * vn[lock] > kPandaUpper[lock] ? 1 : -1;
      lock_v[lock] = ((locked[lock] > 0 ? kPandaUpper[lock] : kPandaLower[lock]) - q[lock]) / dt;
      continue;
    }
    const Vec held = full * vn - rhs;  // the impulse each held joint needs
    int release = -1;
    for (int j = 0; j < kN && release < 0; ++j)
      if (locked[j] * held[j] > 0.0) release = j;  // an upper limit may only push down, a lower only up
    if (release < 0) break;
    locked[release] = 0;
  }
  // Contacts see the held joints as rigid this step (their rows and columns are eliminated).
  Mat response = llt.solve(Mat::Identity());
  for (int j = 0; j < kN; ++j)
    if (locked[j]) {
      response.row(j).setZero();
      response.col(j).setZero();
    }
  for (int r = 0; r < kN; ++r)
    for (int c = 0; c < kN; ++c) dr.response[r * kN + c] = response(r, c);
  for (int j = 0; j < kN; ++j) {
    dr.gain[j] = gain[j];
    dr.v_target[j] = vt[j];
    s.robot->setJointVel(kDofLink[j], vn[j]);
  }
}

void RobotWithoutGravityWorld::solveConstraints(btContactSolverInfo& info) {
  // btMultiBodyDynamicsWorld::solveConstraints with the drives' implicit step in between.
  solveExternalForces(info);
  drive_step(scene_);
  buildIslands();
  solveInternalConstraints(info);
}

btScalar ImplicitDriveSolver::solveGroupCacheFriendlySetup(btCollisionObject** bodies, int n_bodies,
                                                           btPersistentManifold** manifolds, int n_manifolds,
                                                           btTypedConstraint** constraints, int n_constraints,
                                                           const btContactSolverInfo& info, btIDebugDraw* draw) {
  const btScalar out = btMultiBodyConstraintSolver::solveGroupCacheFriendlySetup(
      bodies, n_bodies, manifolds, n_manifolds, constraints, n_constraints, info, draw);
  const double relaxation = info.m_sor;
  patch(m_multiBodyNonContactConstraints, relaxation);
  patch(m_multiBodyNormalContactConstraints, relaxation);
  patch(m_multiBodyFrictionContactConstraints, relaxation);
  patch(m_multiBodyTorsionalFrictionContactConstraints, relaxation);
  patch(m_multiBodySpinningFrictionContactConstraints, relaxation);
  return out;
}

void ImplicitDriveSolver::patch(btMultiBodyConstraintArray& rows, double relaxation) {
  const btMultiBody* robot = scene_.robot.get();
  const double* a = scene_.drives.response.data();
  for (int i = 0; i < rows.size(); ++i) {
    btMultiBodySolverConstraint& c = rows[i];
    double old_part = 0.0, new_part = 0.0;
    for (int side = 0; side < 2; ++side) {
      if ((side == 0 ? c.m_multiBodyA : c.m_multiBodyB) != robot) continue;
      const int at = side == 0 ? c.m_jacAindex : c.m_jacBindex;
      const double* jac = &m_data.m_jacobians[at];
      double* dv = &m_data.m_deltaVelocitiesUnitImpulse[at];
      for (int k = 0; k < kRow; ++k) old_part += jac[k] * dv[k];
      for (int k = 0; k < 6; ++k) dv[k] = 0.0;  // the base is fixed
      for (int r = 0; r < kN; ++r) {
        double sum = 0.0;
        for (int k = 0; k < kN; ++k) sum += a[r * kN + k] * jac[6 + k];
        dv[6 + r] = sum;
        new_part += jac[6 + r] * sum;
      }
    }
    if (c.m_jacDiagABInv <= 0.0) continue;
    // 1 / jacDiagABInv = relaxation^-1 (J_A W_A J_A' + J_B W_B J_B' + cfm): swap the robot's part.
    const double denom = relaxation / c.m_jacDiagABInv - old_part + new_part;
    if (!(denom > 1e-12)) {  // a row acting only on joints held at a limit this step: inert
      c.m_jacDiagABInv = 0.0;
      c.m_rhs = c.m_rhsPenetration = 0.0;
      continue;
    }
    const double scale = (relaxation / denom) / c.m_jacDiagABInv;
    c.m_jacDiagABInv *= scale;
    c.m_rhs *= scale;
    c.m_rhsPenetration *= scale;
    c.m_cfm *= scale;
  }
}

}  // namespace mimic::physics::bullet::scene
