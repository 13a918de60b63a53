module;
#include <span>
#include <vector>
export module mimic.physics.bullet:articulation;
import :chain;

export namespace mimic::physics::bullet {

/// MuJoCo's per-joint parameters that Bullet has no notion of.
struct DofParams {
  double armature = 0.0;  // rotor inertia added to diag(M) (MuJoCo `armature`)
  double damping = 0.0;   // explicit joint torque -damping * q' at every RK4 stage
  double gear = 0.0;      // motor torque gear * clip(ctrl, ctrl_low, ctrl_high); 0 = unactuated
  double ctrl_low = 0.0;  // ctrlrange; MuJoCo clamps ctrl (ctrllimited)
  double ctrl_high = 0.0;
  bool limited = false;  // a soft limit acts outside [range_low, range_high]
  double range_low = 0.0;
  double range_high = 0.0;
};

/// MuJoCo's soft-constraint parameters (defaults: solref (0.02, 1), solimp (0.9, 0.95, 0.001, 0.5, 2)).
struct SoftLimit {
  double timeconst = 0.02;  // solref[0]; raised to 2 * timestep as MuJoCo's refsafe does
  double dampratio = 1.0;   // solref[1]
  double dmin = 0.9;        // impedance at zero violation
  double dmax = 0.95;       // impedance at |violation| >= width
  double width = 0.001;     // violation over which the impedance rises
  double midpoint = 0.5;    // sigmoid midpoint (fraction of width)
  double power = 2.0;       // sigmoid power
};

/// A chain plus MuJoCo's joint model and integrator settings.
struct ArticulationDesc {
  ChainDesc chain;
  std::vector<DofParams> dofs;  // (n_dofs) one per link
  double timestep = 0.01;       // RK4 step (MuJoCo option/timestep)
  int substeps = 1;             // RK4 steps per env step (Gymnasium frame_skip)
  SoftLimit limit;
};

/// MuJoCo-style forward dynamics on a Bullet chain: Bullet supplies M(q) and the bias forces at
/// every evaluation; this adds armature, joint damping, clamped motor torques and MuJoCo's
/// soft joint limits (the same reference-acceleration law, one-sided, solved exactly), and
/// integrates classic RK4 (MuJoCo's mj_RungeKutta, ctrl held over the stages). Mutable: the
/// chain caches the last evaluated state, which is how stale kinematics are reproduced.
class Articulation {
 public:
  /// Builds the chain; aborts if dofs and links disagree.
  explicit Articulation(const ArticulationDesc& desc);
  /// Degrees of freedom.
  [[nodiscard]] int dofs() const { return n_; }
  /// The description it was built from.
  [[nodiscard]] const ArticulationDesc& desc() const { return desc_; }
  /// Joint accelerations q'' (dofs) at (q, q') with ctrl (dofs; entries of unactuated joints ignored).
  void acceleration(std::span<const double> q, std::span<const double> qd, std::span<const double> ctrl,
                    std::span<double> qdd);
  /// One env step in place: `substeps` RK4 steps with ctrl held. Afterwards the chain holds
  /// the last stage's configuration q0 + h * v3 of the last substep, which is what MuJoCo's
  /// data.xpos shows after mj_step (read it with chain().point_world).
  void step(std::span<double> q, std::span<double> qd, std::span<const double> ctrl);
  /// step() on copies of q and qd (dofs each), written back only when every entry came out
  /// finite: a blown-up env keeps its pre-step state (and is flagged by the caller). Returns
  /// whether the step was committed.
  bool step_if_finite(std::span<double> q, std::span<double> qd, std::span<const double> ctrl);
  /// The underlying chain, for kinematic queries.
  [[nodiscard]] Chain& chain() { return chain_; }
  /// The underlying chain, for kinematic queries.
  [[nodiscard]] const Chain& chain() const { return chain_; }

 private:
  void apply_limits(std::span<const double> q, std::span<const double> qd, const double* minv, const double* lu,
                    const int* piv, std::span<double> qdd) const;
  void armature_matrix(const double* minv, double* k) const;  // I + M_b^-1 diag(armature)
  bool any_limit_active(std::span<const double> q) const;

  ArticulationDesc desc_;
  Chain chain_;
  int n_ = 0;
  double timeconst_ = 0.0;          // solref time constant after refsafe
  bool has_armature_ = false;       // some joint has armature: M_b^-1 needed every evaluation
  std::vector<double> invweight0_;  // (n_dofs) diag(M^-1) at q = 0, MuJoCo's dof_invweight0
};

}  // namespace mimic::physics::bullet
