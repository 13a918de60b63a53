module;
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <span>
module mimic.physics.bullet;
import :panda_urdf;
import mimic.core;

// The IK mirrors SAPIEN 3's PinocchioModel.compute_inverse_kinematics, which ManiSkill 3.0.1's CPU
// pd_ee_* controllers call with max_iterations = 100: the same error (log6 of the link7 frame,
// the TCP frame's parent joint), the same Jacobian (-Jlog6 times the joint's LOCAL Jacobian), the
// same damped step and the same lowest-error bookkeeping, so its solutions agree with the
// recorded drive targets to round-off, not merely to the convergence tolerance.
namespace mimic::physics::bullet {
namespace {

using Mat3 = Eigen::Matrix3d;
using V3 = Eigen::Vector3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using V6 = Eigen::Matrix<double, 6, 1>;
using Jac = Eigen::Matrix<double, 6, kPandaArmDofs>;
using VQ = Eigen::Matrix<double, kPandaArmDofs, 1>;

struct Frame {
  Mat3 r;
  V3 p;
};

Mat3 skew(const V3& v) {
  Mat3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

Mat3 rot_x(double a) { return Eigen::AngleAxisd(a, V3::UnitX()).toRotationMatrix(); }
Mat3 rot_z(double a) { return Eigen::AngleAxisd(a, V3::UnitZ()).toRotationMatrix(); }

// The fixed rotations Rx(roll) of the seven joint origins, computed once.
const std::array<Mat3, kPandaArmDofs>& joint_rolls() {
  static const std::array<Mat3, kPandaArmDofs> rolls = [] {
    std::array<Mat3, kPandaArmDofs> r;
    for (int k = 0; k < kPandaArmDofs; ++k) r[k] = rot_x(urdf::kArmJoints[k].roll);
    return r;
  }();
  return rolls;
}

// frames[k] = base-frame pose of link k+1 (so frames[6] is link7, the IK's joint frame).
void arm_frames(const VQ& q, std::array<Frame, kPandaArmDofs>& frames) {
  const auto& rolls = joint_rolls();
  Mat3 r = Mat3::Identity();
  V3 p = V3::Zero();
  for (int k = 0; k < kPandaArmDofs; ++k) {
    const auto& xyz = urdf::kArmJoints[k].xyz;
    p += r * V3(xyz[0], xyz[1], xyz[2]);
    r = r * rolls[k] * rot_z(q[k]);
    frames[k] = {r, p};
  }
}

// Rotation vector of r (pinocchio's log3) and its angle.
V3 log3(const Mat3& r, double& theta) {
  const Eigen::AngleAxisd aa(r);
  theta = aa.angle();
  return aa.angle() * aa.axis();
}

// pinocchio's Jlog3: the inverse right Jacobian of SO(3) at rotation vector w (angle theta).
Mat3 jlog3(double theta, const V3& w) {
  double alpha = 0.0, diag = 0.0;
  if (theta < 1e-5) {
    alpha = 1.0 / 12.0 + theta * theta / 720.0;
    diag = 0.5 * (2.0 - theta * theta / 6.0);
  } else {
    const double st_1mct = std::sin(theta) / (1.0 - std::cos(theta));
    alpha = 1.0 / (theta * theta) - st_1mct / (2.0 * theta);
    diag = 0.5 * theta * st_1mct;
  }
  Mat3 j = alpha * w * w.transpose();
  j.diagonal().array() += diag;
  return j + 0.5 * skew(w);
}

V6 log6(const Mat3& r, const V3& p) {
  double t = 0.0;
  const V3 w = log3(r, t);
  double alpha = 0.0, beta = 0.0;
  if (t < 1e-5) {
    alpha = 1.0 - t * t / 12.0 - t * t * t * t / 720.0;
    beta = 1.0 / 12.0 + t * t / 720.0;
  } else {
    const double st = std::sin(t), ct = std::cos(t);
    alpha = t * st / (2.0 * (1.0 - ct));
    beta = 1.0 / (t * t) - st / (2.0 * t * (1.0 - ct));
  }
  V6 out;
  out.head<3>() = alpha * p - 0.5 * w.cross(p) + (beta * w.dot(p)) * w;
  out.tail<3>() = w;
  return out;
}

Mat6 jlog6(const Mat3& r, const V3& p) {
  double t = 0.0;
  const V3 w = log3(r, t);
  const Mat3 a = jlog3(t, w);
  double beta = 0.0, beta_dot_over_theta = 0.0;
  if (t < 1e-5) {
    beta = 1.0 / 12.0 + t * t / 720.0;
    beta_dot_over_theta = 1.0 / 360.0;
  } else {
    const double tinv = 1.0 / t, t2inv = tinv * tinv;
    const double st = std::sin(t), ct = std::cos(t);
    const double inv_2_2ct = 1.0 / (2.0 * (1.0 - ct));
    beta = t2inv - st * tinv * inv_2_2ct;
    beta_dot_over_theta = -2.0 * t2inv * t2inv + (1.0 + st * tinv) * t2inv * inv_2_2ct;
  }
  const double wtp = w.dot(p);
  const V3 tmp = (beta_dot_over_theta * wtp) * w - (t * t * beta_dot_over_theta + 2.0 * beta) * p;
  Mat3 c = tmp * w.transpose() + beta * w * p.transpose();
  c.diagonal().array() += wtp * beta;
  c += 0.5 * skew(p);
  Mat6 out = Mat6::Zero();
  out.topLeftCorner<3, 3>() = a;
  out.topRightCorner<3, 3>() = c * a;
  out.bottomRightCorner<3, 3>() = a;
  return out;
}

// Joint-k columns of link7's LOCAL Jacobian: the twist of link7's frame (origin velocity and
// angular velocity, both in link7's axes) per unit joint velocity.
Jac local_jacobian(const std::array<Frame, kPandaArmDofs>& f) {
  const Frame& e = f[kPandaArmDofs - 1];
  Jac j;
  for (int k = 0; k < kPandaArmDofs; ++k) {
    const V3 z = f[k].r.col(2);
    j.col(k).head<3>() = e.r.transpose() * z.cross(e.p - f[k].p);
    j.col(k).tail<3>() = e.r.transpose() * z;
  }
  return j;
}

// link7 -> panda_hand_tcp: translation 0.107 + 0.1034 along z and the hand's -pi/4 yaw.
Frame link7_to_tcp() { return {rot_z(urdf::kHandYaw), V3(0.0, 0.0, urdf::kLink8Z + urdf::kTcpZ)}; }

Frame to_frame(const Pose& m) {
  const Eigen::Quaterniond q(m.q[0], m.q[1], m.q[2], m.q[3]);
  return {q.toRotationMatrix(), V3(m.p[0], m.p[1], m.p[2])};
}

}  // namespace

std::array<double, 6> se3_log(const Pose& m) {
  const Frame f = to_frame(m);
  const V6 v = log6(f.r, f.p);
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

Pose se3_exp(std::span<const double> twist) {
  core::check(twist.size() == 6, "se3_exp: needs a 6-vector (v, w)");
  const V3 v(twist[0], twist[1], twist[2]), w(twist[3], twist[4], twist[5]);
  const double t = w.norm();
  Mat3 vmat = Mat3::Identity();
  Mat3 r = Mat3::Identity();
  if (t > 0.0) {
    const Mat3 s = skew(w);
    r = Eigen::AngleAxisd(t, w / t).toRotationMatrix();
    vmat += (1.0 - std::cos(t)) / (t * t) * s + (t - std::sin(t)) / (t * t * t) * s * s;
  }
  const V3 p = vmat * v;
  const Eigen::Quaterniond q(r);
  return {{p.x(), p.y(), p.z()}, {q.w(), q.x(), q.y(), q.z()}};
}

std::array<double, 36> se3_jlog(const Pose& m) {
  const Frame f = to_frame(m);
  const Mat6 j = jlog6(f.r, f.p);
  std::array<double, 36> out;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) out[r * 6 + c] = j(r, c);
  return out;
}

IkResult panda_ik_clik(const Pose& target, std::span<const double> q0, const ClikOptions& options) {
  core::check(q0.size() >= kPandaArmDofs, "panda_ik_clik: needs 7 arm joint positions");
  const Frame tcp = to_frame(target), l2j = link7_to_tcp();
  // The desired link7 frame: target * l2j^-1.
  const Frame des{tcp.r * l2j.r.transpose(), tcp.p - tcp.r * l2j.r.transpose() * l2j.p};
  VQ q;
  for (int k = 0; k < kPandaArmDofs; ++k) q[k] = q0[k];
  IkResult out;
  VQ best = q;
  double best_error = 1e10;
  std::array<Frame, kPandaArmDofs> f;
  for (int i = 0; i < options.max_iterations; ++i) {
    arm_frames(q, f);
    const Frame& e = f[kPandaArmDofs - 1];
    // iMd = oMi^-1 oMdes and its inverse dMi, whose Jlog6 SAPIEN takes.
    const Mat3 r_id = e.r.transpose() * des.r;
    const V3 p_id = e.r.transpose() * (des.p - e.p);
    const V6 err = log6(r_id, p_id);
    const double norm = err.norm();
    out.iterations = i + 1;
    if (norm < best_error) {
      best_error = norm;
      best = q;
    }
    if (norm < options.eps) {
      out.success = true;
      break;
    }
    const Jac j = -jlog6(r_id.transpose(), -(r_id.transpose() * p_id)) * local_jacobian(f);
    Mat6 jjt = j * j.transpose();
    jjt.diagonal().array() += options.damp;
    const VQ v = -(j.transpose() * jjt.ldlt().solve(err));
    q += options.dt * v;
  }
  for (int k = 0; k < kPandaArmDofs; ++k) out.q[k] = best[k];
  out.error = best_error;
  return out;
}

std::array<double, kPandaArmDofs> panda_ik_lm_step(std::span<const double> q0, std::span<const double> delta,
                                                   double lambda, double alpha) {
  core::check(q0.size() >= kPandaArmDofs && delta.size() == 6, "panda_ik_lm_step: needs 7 joints and a 6-D delta");
  std::array<double, 6 * kPandaArmDofs> jbuf;
  panda_tcp_jacobian(q0.first(kPandaArmDofs), jbuf);
  const Eigen::Map<const Eigen::Matrix<double, 6, kPandaArmDofs, Eigen::RowMajor>> j(jbuf.data());
  const Eigen::Map<const V6> d(delta.data());
  Eigen::Matrix<double, kPandaArmDofs, kPandaArmDofs> a = j.transpose() * j;
  a.diagonal().array() += lambda;
  const VQ dq = a.ldlt().solve(j.transpose() * d);
  std::array<double, kPandaArmDofs> out;
  for (int k = 0; k < kPandaArmDofs; ++k) out[k] = q0[k] + alpha * dq[k];
  return out;
}

}  // namespace mimic::physics::bullet
