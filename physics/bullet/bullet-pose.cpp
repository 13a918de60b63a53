module;
#include <array>
#include <cmath>
module mimic.physics.bullet;

namespace mimic::physics::bullet {

Quat quat_multiply(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

Quat quat_conjugate(const Quat& q) { return {q[0], -q[1], -q[2], -q[3]}; }

Vec3 quat_rotate(const Quat& q, const Vec3& v) {
  // v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z): two cross products instead of a matrix.
  const double ux = q[1], uy = q[2], uz = q[3], w = q[0];
  const double tx = 2.0 * (uy * v[2] - uz * v[1]);
  const double ty = 2.0 * (uz * v[0] - ux * v[2]);
  const double tz = 2.0 * (ux * v[1] - uy * v[0]);
  return {v[0] + w * tx + (uy * tz - uz * ty), v[1] + w * ty + (uz * tx - ux * tz),
          v[2] + w * tz + (ux * ty - uy * tx)};
}

std::array<double, 9> quat_to_matrix(const Quat& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

Quat quat_from_axis_angle(const Vec3& axis, double angle) {
  const double s = std::sin(0.5 * angle);
  return {std::cos(0.5 * angle), s * axis[0], s * axis[1], s * axis[2]};
}

Quat quat_from_euler_xyz(const Vec3& angles) {
  const Quat qx = quat_from_axis_angle({1.0, 0.0, 0.0}, angles[0]);
  const Quat qy = quat_from_axis_angle({0.0, 1.0, 0.0}, angles[1]);
  const Quat qz = quat_from_axis_angle({0.0, 0.0, 1.0}, angles[2]);
  Quat q = quat_multiply(quat_multiply(qx, qy), qz);
  // PyTorch3D's matrix_to_quaternion returns the w >= 0 representative.
  if (q[0] < 0.0)
    for (double& c : q) c = -c;
  return q;
}

Pose compose(const Pose& a, const Pose& b) {
  const Vec3 r = quat_rotate(a.q, b.p);
  return {{a.p[0] + r[0], a.p[1] + r[1], a.p[2] + r[2]}, quat_multiply(a.q, b.q)};
}

Pose inverse(const Pose& a) {
  const Quat c = quat_conjugate(a.q);
  const Vec3 r = quat_rotate(c, a.p);
  return {{-r[0], -r[1], -r[2]}, c};
}

}  // namespace mimic::physics::bullet
