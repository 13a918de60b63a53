module;
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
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
  // Discrete Riccati equation by fixed-point iteration:
  // P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA.
  Mat4 p{};
  for (int k = 0; k < 4; ++k) p[k][k] = options.q[k];
  for (int it = 0; it < 100000; ++it) {
    Vec4 pb{};  // P B
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) pb[r] += p[r][k] * b[k];
    double s = options.r;
    for (int k = 0; k < 4; ++k) s += b[k] * pb[k];
    Vec4 bpa{};  // B'PA
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k) bpa[c] += pb[k] * a[k][c];
    Mat4 pa{};  // P A
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) pa[r][c] += p[r][k] * a[k][c];
    Mat4 next{};
    double change = 0.0, scale = 0.0;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        double v = (r == c ? options.q[r] : 0.0) - bpa[r] * bpa[c] / s;
        for (int k = 0; k < 4; ++k) v += a[k][r] * pa[k][c];
        next[r][c] = v;
        change = std::max(change, std::abs(v - p[r][c]));
        scale = std::max(scale, std::abs(v));
      }
    p = next;
    for (int c = 0; c < 4; ++c) gain_[c] = bpa[c] / s;
    if (change <= 1e-13 * scale) break;
  }
  for (const double k : gain_) core::check(std::isfinite(k), "inverted-pendulum LQR: Riccati iteration diverged");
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
