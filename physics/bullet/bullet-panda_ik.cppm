module;
#include <array>
#include <span>
export module mimic.physics.bullet:panda_ik;
import :pose;
import :panda;

export namespace mimic::physics::bullet {

/// Settings of SAPIEN's CLIK (PinocchioModel.compute_inverse_kinematics), with the values
/// ManiSkill's CPU pd_ee_* controllers use: 100 iterations, eps 1e-4, step 0.1, damping 1e-6.
struct ClikOptions {
  int max_iterations = 100;
  double eps = 1e-4;   // success when ||log6(error)|| < eps (metres and radians mixed, as SAPIEN)
  double dt = 0.1;     // fraction of the damped Newton step taken per iteration
  double damp = 1e-6;  // added to the diagonal of J J^T
};

/// What an IK solve returned.
struct IkResult {
  std::array<double, kPandaArmDofs> q{};  // the lowest-error iterate (the solution on success)
  bool success = false;                   // converged within max_iterations
  int iterations = 0;                     // forward-kinematics evaluations made
  double error = 0.0;                     // ||log6|| of the returned q
};

/// ManiSkill's CPU IK for the TCP: closed-loop IK on the error e = log6(T7(q)^-1 T7*) of the
/// link7 frame (T7* = target * (link7 -> TCP)^-1) with J = -Jlog6 * J_local,
/// q <- q - dt J^T (J J^T + damp I)^-1 e, from q0; returns the lowest-error iterate, as SAPIEN
/// does. `target` is the TCP pose in the base frame; q0 has the 7 arm joints. Joint limits are
/// not enforced (the simulator's are).
IkResult panda_ik_clik(const Pose& target, std::span<const double> q0, const ClikOptions& options = {});

/// ManiSkill's GPU IK (one Levenberg-Marquardt step): q0 + alpha (J^T J + lambda I)^-1 J^T d with
/// J the base-frame TCP Jacobian and d = [dp; rotation as XYZ Euler angles] (6).
std::array<double, kPandaArmDofs> panda_ik_lm_step(std::span<const double> q0, std::span<const double> delta,
                                                   double lambda = 1e-4, double alpha = 1.0);

/// pinocchio's log6 of a transform: (v, w) with w = log3(R), v = V(w)^-1 p (6, linear first).
std::array<double, 6> se3_log(const Pose& m);
/// pinocchio's exp6 (the inverse of se3_log).
Pose se3_exp(std::span<const double> twist);
/// pinocchio's Jlog6: d log6(M exp6(d)) / d d at d = 0 (6 x 6, row-major).
std::array<double, 36> se3_jlog(const Pose& m);

}  // namespace mimic::physics::bullet
