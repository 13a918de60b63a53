module;
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>
module mimic.physics.bullet;
import mimic.core;

namespace mimic::physics::bullet {
namespace {

// Cholesky factor (lower, row-major, in place) of an SPD n x n matrix.
void cholesky(int n, double* a) {
  for (int j = 0; j < n; ++j) {
    double d = a[j * n + j];
    for (int k = 0; k < j; ++k) d -= a[j * n + k] * a[j * n + k];
    d = std::sqrt(d);
    a[j * n + j] = d;
    for (int i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
      for (int k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / d;
    }
  }
}

// Solves L L^T x = b in place.
void cholesky_solve(int n, const double* l, double* x) {
  for (int i = 0; i < n; ++i) {
    double s = x[i];
    for (int k = 0; k < i; ++k) s -= l[i * n + k] * x[k];
    x[i] = s / l[i * n + i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (int k = i + 1; k < n; ++k) s -= l[k * n + i] * x[k];
    x[i] = s / l[i * n + i];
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
  // MuJoCo scales the constraint regulariser by dof_invweight0, diag(M^-1) at qpos0 (= 0 here).
  double m[kMaxDofs * kMaxDofs];
  double c[kMaxDofs];
  const double zeros[kMaxDofs] = {};
  chain_.set_state(std::span<const double>(zeros, n_), std::span<const double>(zeros, n_));
  chain_.mass_and_bias(std::span<double>(m, n_ * n_), std::span<double>(c, n_));
  for (int k = 0; k < n_; ++k) m[k * n_ + k] += desc.dofs[k].armature;
  cholesky(n_, m);
  invweight0_.assign(n_, 0.0);
  for (int k = 0; k < n_; ++k) {
    double e[kMaxDofs] = {};
    e[k] = 1.0;
    cholesky_solve(n_, m, e);
    invweight0_[k] = e[k];
  }
}

void Articulation::acceleration(std::span<const double> q, std::span<const double> qd, std::span<const double> ctrl,
                                std::span<double> qdd) {
  const int n = n_;
  double m[kMaxDofs * kMaxDofs];
  double c[kMaxDofs];
  chain_.set_state(q, qd);
  chain_.mass_and_bias(std::span<double>(m, n * n), std::span<double>(c, n));
  for (int k = 0; k < n; ++k) {
    const DofParams& p = desc_.dofs[k];
    m[k * n + k] += p.armature;
    const double torque = p.gear != 0.0 ? p.gear * std::clamp(ctrl[k], p.ctrl_low, p.ctrl_high) : 0.0;
    qdd[k] = torque - p.damping * qd[k] - c[k];
  }
  cholesky(n, m);
  cholesky_solve(n, m, qdd.data());
  apply_limits(q, qd, m, qdd);
}

void Articulation::apply_limits(std::span<const double> q, std::span<const double> qd, const double* chol,
                                std::span<double> qdd) const {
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
  for (int i = 0; i < n_active; ++i) {
    double* col = minv_cols[i];
    for (int k = 0; k < n; ++k) col[k] = 0.0;
    col[active[i]] = 1.0;
    cholesky_solve(n, chol, col);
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

}  // namespace mimic::physics::bullet
