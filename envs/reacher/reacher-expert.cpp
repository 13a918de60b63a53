module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <span>
module mimic.envs.reacher;
import mimic.core;
import mimic.envs.api;
import :noise;

namespace mimic::envs::reacher {
namespace {

double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

class ReacherExpert final : public Expert {
 public:
  explicit ReacherExpert(const ReacherExpertOptions& o) : options_(o) {}

  void prepare(int n_envs, std::uint64_t seed) override { noise_.prepare(n_envs, seed); }

  void begin_episode(int, std::span<const double>) override {}

  void act(int i, std::span<const double> obs, std::span<double> action) override {
    core::check(obs.size() >= 8 && action.size() == 2, "reacher expert: needs obs[0:8] and 2 actions");
    const double q0 = std::atan2(obs[2], obs[0]);
    const double q1 = std::atan2(obs[3], obs[1]);
    const double tx = obs[4], ty = obs[5];
    constexpr double l1 = kLink0Length, l2 = kLink1Length;
    // Elbow angle of a two-link arm reaching (tx, ty); targets closer than |l1 - l2| or beyond
    // l1 + l2 get the nearest reachable pose. Keep clear of joint1's soft limit.
    const double c2 = std::clamp((tx * tx + ty * ty - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
    const double elbow = std::min(std::acos(c2), kJoint1Range - 0.05);
    const double bearing = std::atan2(ty, tx);
    double best_e0 = 0.0, best_e1 = 0.0, best_cost = INFINITY;
    for (const double s : {1.0, -1.0}) {
      const double t1 = s * elbow;
      const double t0 = bearing - std::atan2(l2 * std::sin(t1), l1 + l2 * std::cos(t1));
      const double e0 = wrap_angle(t0 - q0), e1 = t1 - q1;  // joint1 is limited: no wrap
      const double cost = std::abs(e0) + std::abs(e1);
      if (cost < best_cost) {
        best_cost = cost;
        best_e0 = e0;
        best_e1 = e1;
      }
    }
    // q'' ~ (200 u - q') / 1: the armature (1) dominates M, so a joint-space PD that cancels
    // the damping is a near-linear critically damped loop.
    const double e[2] = {best_e0, best_e1};
    for (int k = 0; k < 2; ++k) {
      const double v = obs[6 + k];
      action[k] = (options_.kp * e[k] - options_.kd * v + kJointDamping * v) / kGear;
      action[k] = std::clamp(action[k], -1.0, 1.0);
    }
    noise_.add(i, options_.noise_std, action, "reacher expert");
  }

 private:
  ReacherExpertOptions options_;
  ActionNoise noise_;
};

}  // namespace

std::unique_ptr<Expert> make_reacher_expert(const ReacherExpertOptions& options) {
  return std::make_unique<ReacherExpert>(options);
}

}  // namespace mimic::envs::reacher
