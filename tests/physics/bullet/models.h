// Chain descriptions of the Reacher arm and the InvertedPendulum cart-pole, written from the
// constants of docs/environments.md §2.1, §3.1 (MuJoCo 2.2.2's compiled values), and their closed-form dynamics
// (docs/environments.md §2.2, §3.2), the oracles the Bullet chain is checked against.
#pragma once
#include <cmath>

namespace testmodels {

inline constexpr double kLinkMass = 0.035604716740684321;
inline constexpr double kLinkIzz = 3.9175660390264734e-5;
inline constexpr double kLinkIxx = 1.7383479349863525e-6;
inline constexpr double kTipMass = 0.0041887902047863914;
inline constexpr double kTipI = 1.6755160819145565e-7;

// Reacher closed form (armature included) at (q1, q0', q1'): M row-major and bias c, M q'' + c = tau.
inline void reacher_closed_form(double q1, double v0, double v1, double m[4], double c[2]) {
  m[0] = 1.0007051618870249 + 0.00044820055191214386 * std::cos(q1);
  m[1] = m[2] = 0.00017903936532808232 + 0.00022410027595607193 * std::cos(q1);
  m[3] = 1.000179039365328;
  const double h = 0.00022410027595607193 * std::sin(q1);
  c[0] = -h * (2.0 * v0 * v1 + v1 * v1);
  c[1] = h * v0 * v0;
}

inline void pendulum_closed_form(double th, double vth, double m[4], double c[2]) {
  m[0] = 15.490567153329286;
  m[1] = m[2] = 1.5055774924089917 * std::cos(th) - 0.0025092958206816532 * std::sin(th);
  m[3] = 0.64042426924369633;
  c[0] = -(1.5055774924089917 * std::sin(th) + 0.0025092958206816532 * std::cos(th)) * vth * vth;
  c[1] = -(14.769715200532211 * std::sin(th) + 0.024616192000887018 * std::cos(th));
}

}  // namespace testmodels
