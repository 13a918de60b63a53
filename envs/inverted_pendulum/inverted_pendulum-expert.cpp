module;
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>
module mimic.envs.inverted_pendulum;
import mimic.core;
import mimic.envs.api;
import mimic.physics.bullet;

namespace mimic::envs::inverted_pendulum {
namespace {

using Mat4 = std::array<std::array<double, 4>, 4>;
using Vec4 = std::array<double, 4>;

// One env step of the model from state s under action u (the map the controller acts on).
Vec4 env_step(physics::bullet::Articulation& art, const Vec4& s, double u) {
  double q[2] = {s[0], s[1]}, v[2] = {s[2], s[3]};
  const double ctrl[2] = {u, 0.0};
  art.step(q, v, ctrl);
  return {q[0], q[1], v[0], v[1]};
}

Mat4 mul(const Mat4& x, const Mat4& y) {
  Mat4 z{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k) z[r][c] += x[r][k] * y[k][c];
  return z;
}

Mat4 add(const Mat4& x, const Mat4& y) {
  Mat4 z{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) z[r][c] = x[r][c] + y[r][c];
  return z;
}

Mat4 transpose(const Mat4& x) {
  Mat4 z{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) z[r][c] = x[c][r];
  return z;
}

// Gauss-Jordan inverse with partial pivoting.
Mat4 invert4(Mat4 m) {
  Mat4 inv{};
  for (int r = 0; r < 4; ++r) inv[r][r] = 1.0;
  for (int c = 0; c < 4; ++c) {
    int piv = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(m[r][c]) > std::abs(m[piv][c])) piv = r;
    std::swap(m[c], m[piv]);
    std::swap(inv[c], inv[piv]);
    const double d = 1.0 / m[c][c];
    for (int k = 0; k < 4; ++k) {
      m[c][k] *= d;
      inv[c][k] *= d;
    }
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      const double f = m[r][c];
      for (int k = 0; k < 4; ++k) {
        m[r][k] -= f * m[c][k];
        inv[r][k] -= f * inv[c][k];
      }
    }
  }
  return inv;
}

}  // namespace

Lqr::Lqr(const LqrOptions& options) : options_(options) {
  physics::bullet::Articulation art(inverted_pendulum_model(options.legacy_capsule_inertia));
  // Equilibrium: the pole angle where the hinge acceleration vanishes at rest (Newton).
  double theta = 0.0;
  const auto hinge_acc = [&](double th) {
    const double q[2] = {0.0, th}, v[2] = {0.0, 0.0}, ctrl[2] = {0.0, 0.0};
    double a[2];
    art.acceleration(q, v, ctrl, a);
    return a[1];
  };
  for (int it = 0; it < 20; ++it) {
    const double eps = 1e-7;
    const double f = hinge_acc(theta);
    const double df = (hinge_acc(theta + eps) - hinge_acc(theta - eps)) / (2.0 * eps);
    theta -= f / df;
  }
  equilibrium_ = {0.0, theta, 0.0, 0.0};
  // Linearise the discrete step map s' = f(s, u) at (s_eq, 0) by central differences.
  Mat4 a{};
  Vec4 b{};
  const double eps = 1e-6;
  for (int c = 0; c < 4; ++c) {
    Vec4 sp = equilibrium_, sm = equilibrium_;
    sp[c] += eps;
    sm[c] -= eps;
    const Vec4 fp = env_step(art, sp, 0.0), fm = env_step(art, sm, 0.0);
    for (int r = 0; r < 4; ++r) a[r][c] = (fp[r] - fm[r]) / (2.0 * eps);
  }
  {
    const Vec4 fp = env_step(art, equilibrium_, eps), fm = env_step(art, equilibrium_, -eps);
    for (int r = 0; r < 4; ++r) b[r] = (fp[r] - fm[r]) / (2.0 * eps);
  }
  // Discrete Riccati equation P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA by the structure-
  // preserving doubling algorithm: quadratic convergence. (The plain Riccati recursion creeps
  // towards P along the cart's near-unit modes and then diverges on round-off at the pole's
  // unstable rate.)
  Mat4 ak = a, gk{}, hk{};
  for (int r = 0; r < 4; ++r) {
    hk[r][r] = options.q[r];
    for (int c = 0; c < 4; ++c) gk[r][c] = b[r] * b[c] / options.r;
  }
  for (int it = 0; it < 100; ++it) {
    Mat4 w{};  // (I + G H)^-1
    {
      Mat4 m{};
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
          m[r][c] = r == c ? 1.0 : 0.0;
          for (int k = 0; k < 4; ++k) m[r][c] += gk[r][k] * hk[k][c];
        }
      w = invert4(m);
    }
    const Mat4 wa = mul(w, ak);       // (I + GH)^-1 A
    const Mat4 a_next = mul(ak, wa);  // A (I + GH)^-1 A
    const Mat4 g_next = add(gk, mul(mul(ak, mul(w, gk)), transpose(ak)));
    const Mat4 h_next = add(hk, mul(mul(transpose(ak), hk), wa));
    double change = 0.0, scale = 0.0;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        change = std::max(change, std::abs(h_next[r][c] - hk[r][c]));
        scale = std::max(scale, std::abs(h_next[r][c]));
      }
    ak = a_next;
    gk = g_next;
    hk = h_next;
    if (change <= 1e-14 * scale) break;
  }
  // K = (R + B'PB)^-1 B'PA.
  Vec4 pb{};
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) pb[r] += hk[r][k] * b[k];
  double s = options.r;
  for (int k = 0; k < 4; ++k) s += b[k] * pb[k];
  for (int c = 0; c < 4; ++c) {
    double v = 0.0;
    for (int k = 0; k < 4; ++k) v += pb[k] * a[k][c];
    gain_[c] = v / s;
  }
  for (const double k : gain_) core::check(std::isfinite(k), "inverted-pendulum LQR: Riccati iteration diverged");
  // The closed loop A - B K must be stable: 2000 steps shrink every initial state.
  for (int c = 0; c < 4; ++c) {
    Vec4 x{};
    x[c] = 1.0;
    for (int t = 0; t < 2000; ++t) {
      const double u = -(gain_[0] * x[0] + gain_[1] * x[1] + gain_[2] * x[2] + gain_[3] * x[3]);
      Vec4 next{};
      for (int r = 0; r < 4; ++r) {
        next[r] = b[r] * u;
        for (int k = 0; k < 4; ++k) next[r] += a[r][k] * x[k];
      }
      x = next;
    }
    core::check(std::abs(x[0]) + std::abs(x[1]) + std::abs(x[2]) + std::abs(x[3]) < 1e-6,
                "inverted-pendulum LQR: the closed loop is not stable (check the weights)");
  }
}

void Lqr::prepare(int n_envs, std::uint64_t seed) {
  const core::Rng root(seed);
  noise_.clear();
  for (int i = 0; i < n_envs; ++i) noise_.push_back(root.split(static_cast<std::uint64_t>(i)));
}

void Lqr::begin_episode(int, std::span<const double>) {}

void Lqr::act(int i, std::span<const double> obs, std::span<double> action) {
  core::check(obs.size() == 4 && action.size() == 1, "inverted-pendulum LQR: needs a 4-D observation and 1 action");
  double u = 0.0;
  for (int k = 0; k < 4; ++k) u -= gain_[k] * (obs[k] - equilibrium_[k]);
  if (options_.noise_std > 0.0) {
    core::check(i >= 0 && i < static_cast<int>(noise_.size()), "inverted-pendulum LQR: call prepare first");
    u += options_.noise_std * noise_[i].normal();
  }
  action[0] = std::clamp(u, -kCtrlLimit, kCtrlLimit);
}

std::unique_ptr<Expert> make_inverted_pendulum_expert(const LqrOptions& options) {
  return std::make_unique<Lqr>(options);
}

}  // namespace mimic::envs::inverted_pendulum
