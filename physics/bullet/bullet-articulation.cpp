module;
#include <algorithm>
#include <cmath>
#include <span>
#include <utility>
#include <vector>
module mimic.physics.bullet;
import mimic.core;

namespace mimic::physics::bullet {
namespace {

// LU factorisation with partial pivoting of an n x n row-major matrix, in place.
void lu_factor(int n, double* a, int* piv) {
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(a[r * n + c]) > std::abs(a[p * n + c])) p = r;
    piv[c] = p;
    if (p != c)
      for (int k = 0; k < n; ++k) std::swap(a[c * n + k], a[p * n + k]);
    const double inv = 1.0 / a[c * n + c];
    for (int r = c + 1; r < n; ++r) {
      const double f = a[r * n + c] * inv;
      a[r * n + c] = f;
      for (int k = c + 1; k < n; ++k) a[r * n + k] -= f * a[c * n + k];
    }
  }
}

// Solves A x = b in place with the factors of lu_factor.
void lu_solve(int n, const double* lu, const int* piv, double* x) {
  for (int c = 0; c < n; ++c) {
    if (piv[c] != c) std::swap(x[c], x[piv[c]]);
    for (int r = c + 1; r < n; ++r) x[r] -= lu[r * n + c] * x[c];
  }
  for (int r = n - 1; r >= 0; --r) {
    double s = x[r];
    for (int k = r + 1; k < n; ++k) s -= lu[r * n + k] * x[k];
    x[r] = s / lu[r * n + r];
  }
}

// MuJoCo's impedance sigmoid (getimpedance): dmin at zero violation, dmax beyond `width`.
double impedance(const SoftLimit& s, double violation) {
  const double x = std::min(1.0, std::abs(violation) / s.width);
  double y = 1.0;
  if (x < 1.0) {
    if (s.power == 1.0) {
      y = x;
    } else if (x <= s.midpoint) {
      y = std::pow(x, s.power) / std::pow(s.midpoint, s.power - 1.0);
    } else {
      y = 1.0 - std::pow(1.0 - x, s.power) / std::pow(1.0 - s.midpoint, s.power - 1.0);
    }
  }
  return std::clamp(s.dmin + y * (s.dmax - s.dmin), 1e-4, 0.9999);
}

}  // namespace

Articulation::Articulation(const ArticulationDesc& desc)
    : desc_(desc), chain_(desc.chain), n_(static_cast<int>(desc.chain.links.size())) {
  core::check(static_cast<int>(desc.dofs.size()) == n_, "Articulation: one DofParams per link");
  core::check(desc.timestep > 0.0 && desc.substeps > 0, "Articulation: timestep and substeps must be positive");
  timeconst_ = std::max(desc.limit.timeconst, 2.0 * desc.timestep);
  for (const DofParams& p : desc.dofs) has_armature_ = has_armature_ || p.armature != 0.0;
  // MuJoCo scales the constraint regulariser by dof_invweight0, diag(M^-1) at qpos0 (= 0 here),
  // armature included.
  double minv[kMaxDofs * kMaxDofs], a0[kMaxDofs], k[kMaxDofs * kMaxDofs];
  int piv[kMaxDofs];
  const double zeros[kMaxDofs] = {};
  chain_.set_state(std::span<const double>(zeros, n_), std::span<const double>(zeros, n_));
  chain_.inverse_mass_and_free_acceleration(std::span<double>(minv, n_ * n_), std::span<double>(a0, n_));
  armature_matrix(minv, k);
  lu_factor(n_, k, piv);
  invweight0_.assign(n_, 0.0);
  for (int j = 0; j < n_; ++j) {
    double col[kMaxDofs];
    for (int r = 0; r < n_; ++r) col[r] = minv[r * n_ + j];
    lu_solve(n_, k, piv, col);
    invweight0_[j] = col[j];
  }
}

void Articulation::armature_matrix(const double* minv, double* k) const {
  for (int r = 0; r < n_; ++r)
    for (int c = 0; c < n_; ++c) k[r * n_ + c] = (r == c ? 1.0 : 0.0) + minv[r * n_ + c] * desc_.dofs[c].armature;
}

void Articulation::acceleration(std::span<const double> q, std::span<const double> qd, std::span<const double> ctrl,
                                std::span<double> qdd) {
  const int n = n_;
  double tau[kMaxDofs];
  for (int c = 0; c < n; ++c) {
    const DofParams& p = desc_.dofs[c];
    const double motor = p.gear != 0.0 ? p.gear * std::clamp(ctrl[c], p.ctrl_low, p.ctrl_high) : 0.0;
    tau[c] = motor - p.damping * qd[c];
  }
  // Bullet's ABA gives q''_b = M_b^-1 (tau - c) with its own (armature-free) M_b.
  chain_.set_state(q, qd);
  chain_.forward_dynamics(std::span<const double>(tau, n), qdd);
  const bool limit_active = any_limit_active(q);
  if (!has_armature_ && !limit_active) return;  // M_b^-1 is not needed: no delta solves
  // Armature D enters M only: (M_b + D) q'' = tau - c, i.e. (I + M_b^-1 D) q'' = q''_b.
  double minv[kMaxDofs * kMaxDofs], k[kMaxDofs * kMaxDofs];
  int piv[kMaxDofs];
  chain_.inverse_mass(std::span<double>(minv, n * n));
  if (n == 2 && !limit_active) {  // the common case, by Cramer's rule (the hot path of both envs)
    const double d0 = desc_.dofs[0].armature, d1 = desc_.dofs[1].armature;
    const double k00 = 1.0 + minv[0] * d0, k01 = minv[1] * d1, k10 = minv[2] * d0, k11 = 1.0 + minv[3] * d1;
    const double inv_det = 1.0 / (k00 * k11 - k01 * k10);
    const double b0 = qdd[0], b1 = qdd[1];
    qdd[0] = (k11 * b0 - k01 * b1) * inv_det;
    qdd[1] = (k00 * b1 - k10 * b0) * inv_det;
    return;
  }
  armature_matrix(minv, k);
  lu_factor(n, k, piv);
  lu_solve(n, k, piv, qdd.data());
  if (limit_active) apply_limits(q, qd, minv, k, piv, qdd);
}

bool Articulation::any_limit_active(std::span<const double> q) const {
  for (int k = 0; k < n_; ++k) {
    const DofParams& p = desc_.dofs[k];
    if (p.limited && (q[k] < p.range_low || q[k] > p.range_high)) return true;
  }
  return false;
}

void Articulation::apply_limits(std::span<const double> q, std::span<const double> qd, const double* minv,
                                const double* lu, const int* piv, std::span<double> qdd) const {
  const int n = n_;
  int active[kMaxDofs];
  double sign[kMaxDofs], dist[kMaxDofs];
  int n_active = 0;
  for (int k = 0; k < n; ++k) {
    const DofParams& p = desc_.dofs[k];
    if (!p.limited) continue;
    // MuJoCo's joint limit: distance q - low (Jacobian +1) or high - q (Jacobian -1), active
    // below margin 0.
    if (q[k] < p.range_low) {
      active[n_active] = k;
      sign[n_active] = 1.0;
      dist[n_active] = q[k] - p.range_low;
      ++n_active;
    } else if (q[k] > p.range_high) {
      active[n_active] = k;
      sign[n_active] = -1.0;
      dist[n_active] = p.range_high - q[k];
      ++n_active;
    }
  }
  if (n_active == 0) return;
  const SoftLimit& s = desc_.limit;
  const double b = 2.0 / (s.dmax * timeconst_);
  const double kk = 1.0 / (s.dmax * s.dmax * timeconst_ * timeconst_ * s.dampratio * s.dampratio);
  // Columns of M^-1 for the active joints, the constraint-space matrix A + R and the
  // right-hand side aref - J q''_smooth.
  double minv_cols[kMaxDofs][kMaxDofs];
  double a[kMaxDofs][kMaxDofs], rhs[kMaxDofs], f[kMaxDofs];
  for (int i = 0; i < n_active; ++i) {  // (M_b + D)^-1 e_j = (I + M_b^-1 D)^-1 M_b^-1 e_j
    double* col = minv_cols[i];
    for (int k = 0; k < n; ++k) col[k] = minv[k * n + active[i]];
    lu_solve(n, lu, piv, col);
  }
  for (int i = 0; i < n_active; ++i) {
    const int k = active[i];
    for (int j = 0; j < n_active; ++j) a[i][j] = sign[i] * sign[j] * minv_cols[j][k];
    const double imp = impedance(s, dist[i]);
    a[i][i] += std::max(1e-15, (1.0 - imp) / imp * invweight0_[k]);
    const double aref = -b * sign[i] * qd[k] - kk * imp * dist[i];
    rhs[i] = aref - sign[i] * qdd[k];
    f[i] = 0.0;
  }
  // min 1/2 f'(A+R)f - f'rhs subject to f >= 0: exact for one limit, projected Gauss-Seidel
  // (converged far below round-off for the 2-dof chains here) when several are active.
  const int sweeps = n_active == 1 ? 1 : 100;
  for (int it = 0; it < sweeps; ++it)
    for (int i = 0; i < n_active; ++i) {
      double r = rhs[i];
      for (int j = 0; j < n_active; ++j)
        if (j != i) r -= a[i][j] * f[j];
      f[i] = std::max(0.0, r / a[i][i]);
    }
  for (int i = 0; i < n_active; ++i)
    for (int k = 0; k < n; ++k) qdd[k] += minv_cols[i][k] * sign[i] * f[i];
}

void Articulation::step(std::span<double> q, std::span<double> qd, std::span<const double> ctrl) {
  const int n = n_;
  const double h = desc_.timestep;
  double q0[kMaxDofs], v0[kMaxDofs], qs[kMaxDofs], vs[kMaxDofs];
  double vel[4][kMaxDofs], acc[4][kMaxDofs];
  const std::span<const double> qs_view(qs, n), vs_view(vs, n);
  for (int sub = 0; sub < desc_.substeps; ++sub) {
    for (int k = 0; k < n; ++k) {
      q0[k] = q[k];
      v0[k] = qd[k];
      vel[0][k] = qd[k];
    }
    acceleration(std::span<const double>(q0, n), std::span<const double>(v0, n), ctrl, std::span<double>(acc[0], n));
    // MuJoCo's classic tableau: stage i starts from X0 + h * A[i] . F with A = (1/2, 1/2, 1).
    constexpr double kA[3] = {0.5, 0.5, 1.0};
    for (int st = 1; st < 4; ++st) {
      const double w = kA[st - 1] * h;
      for (int k = 0; k < n; ++k) {
        qs[k] = q0[k] + w * vel[st - 1][k];
        vs[k] = v0[k] + w * acc[st - 1][k];
        vel[st][k] = vs[k];
      }
      acceleration(qs_view, vs_view, ctrl, std::span<double>(acc[st], n));
    }
    constexpr double kB[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
    for (int k = 0; k < n; ++k) {
      double dq = kB[0] * vel[0][k], dv = kB[0] * acc[0][k];
      for (int st = 1; st < 4; ++st) {
        dq += kB[st] * vel[st][k];
        dv += kB[st] * acc[st][k];
      }
      q[k] = q0[k] + h * dq;
      qd[k] = v0[k] + h * dv;
    }
  }
}

bool Articulation::step_if_finite(std::span<double> q, std::span<double> qd, std::span<const double> ctrl) {
  core::check(static_cast<int>(q.size()) == n_ && static_cast<int>(qd.size()) == n_,
              "Articulation::step_if_finite: q and qd need one entry per dof");
  double qs[kMaxDofs], vs[kMaxDofs];
  std::copy(q.begin(), q.end(), qs);
  std::copy(qd.begin(), qd.end(), vs);
  step(std::span<double>(qs, n_), std::span<double>(vs, n_), ctrl);
  for (int k = 0; k < n_; ++k)
    if (!(std::isfinite(qs[k]) && std::isfinite(vs[k]))) return false;
  std::copy(qs, qs + n_, q.begin());
  std::copy(vs, vs + n_, qd.begin());
  return true;
}

}  // namespace mimic::physics::bullet
