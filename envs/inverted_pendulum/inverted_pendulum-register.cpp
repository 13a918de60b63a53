// Registers inverted-pendulum and inverted-pendulum-v4 and draws them (see mimic.envs.registry's :plugin partition).
// Compiled into mimic.envs.all through REGISTER in CMakeLists.txt, not into this module's library.
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.inverted_pendulum;
import mimic.envs.registry;

namespace mimic::envs::registry {
namespace ip = inverted_pendulum;
namespace {

// Seen from the side (x right, z up): the rail, the slider limits, the |theta| <= 0.2 band in
// which the episode survives, the cart and the pole. qpos = [cart x, pole angle].
class PendulumScene final : public Scene {
 public:
  [[nodiscard]] core::Expected<void> check(const EnvSpec& spec) const override {
    if (spec.nq >= 2) return {};
    return core::make_error(core::ErrorCode::mismatch,
                            "env " + spec.name + " has nq " + std::to_string(spec.nq) + ", the renderer needs 2");
  }
  [[nodiscard]] View view() const override { return {-1.45, 1.45, -1.1, 1.8}; }
  [[nodiscard]] bool shows_distance() const override { return false; }  // no goal
  void draw(Canvas& c, const EnvSpec& spec, const EnvData& data, int i, int) override {
    constexpr Rgb kArena{0.9, 0.4, 0.6}, kLink{0.0, 0.4, 0.6}, kBand{0.9, 0.2, 0.2};
    const double* qpos = data.qpos.data() + static_cast<std::size_t>(i) * spec.nq;
    const double x = qpos[0], th = qpos[1];
    c.capsule(-1.0, 0, 1.0, 0, 0.02, {0.6, 0.6, 0.6});
    for (const double s : {-1.0, 1.0}) c.capsule(s * 1.0, -0.12, s * 1.0, 0.12, 0.02, kArena);
    std::array<double, 8> band{};
    for (int k = 0; k < 2; ++k) {
      const double s = k == 0 ? -0.2 : 0.2;
      band[4 * k] = x;
      band[4 * k + 1] = 0;
      band[4 * k + 2] = x + 0.7 * std::sin(s);
      band[4 * k + 3] = 0.7 * std::cos(s);
    }
    c.segments(band, c.unit(), kBand, 0.5);
    c.capsule(x - 0.1, 0, x + 0.1, 0, 0.2, kLink);
    // Pole fromto (0,0,0)-(0.001,0,0.6) rotated about +y by theta (theta > 0 tips toward +x).
    const double px = x + 0.001 * std::cos(th) + 0.6 * std::sin(th);
    const double pz = 0.6 * std::cos(th) - 0.001 * std::sin(th);
    c.capsule(x, 0, px, pz, 0.098, {0.7, 0.7, 0.0});
    c.disc(x, 0, 0.03, kArena);
  }
};

core::Expected<ip::InvertedPendulumOptions> parse(const EnvInfo& info, const EnvOptions& options, bool v4) {
  auto kv = parse_params(info, options.params);
  if (!kv) return kv.error();
  ip::InvertedPendulumOptions o;
  o.version = v4 ? ip::Version::v4 : ip::Version::v5;
  if (options.max_steps > 0) o.max_steps = options.max_steps;
  for (const auto& [key, value] : *kv) {
    if (key == "legacy_capsule_inertia") {
      auto b = param_bool(info, key, value);
      if (!b) return b.error();
      o.legacy_capsule_inertia = *b;
    } else {
      auto x = param_double(info, key, value);
      if (!x) return x.error();
      if (*x < 0) {
        return core::make_error(core::ErrorCode::invalid_argument,
                                "option reset_noise_scale=" + value + " for env " + info.name + ": must be >= 0");
      }
      o.reset_noise_scale = *x;
    }
  }
  return o;
}

Entry entry(bool v4) {
  Entry e;
  e.info.name = v4 ? "inverted-pendulum-v4" : "inverted-pendulum";
  e.info.summary = v4 ? "Gymnasium InvertedPendulum-v4 (+1 on the terminating step, as the course), 1000 steps"
                      : "Gymnasium InvertedPendulum-v5, 1000 steps";
  e.info.make_scene = [] { return std::unique_ptr<Scene>(std::make_unique<PendulumScene>()); };
  e.info.expert_modes = {"lqr"};
  e.info.params = {"legacy_capsule_inertia=0|1", "reset_noise_scale=X"};
  const EnvInfo info = e.info;
  e.make_env = [info, v4](const EnvOptions& options) -> core::Expected<std::unique_ptr<Env>> {
    auto o = parse(info, options, v4);
    if (!o) return o.error();
    return ip::make_inverted_pendulum(*o);
  };
  e.make_expert = [info, v4](std::string_view, const EnvOptions& options,
                             double noise) -> core::Expected<std::unique_ptr<Expert>> {
    auto o = parse(info, options, v4);
    if (!o) return o.error();
    ip::LqrOptions lqr;
    lqr.noise_std = noise;
    lqr.legacy_capsule_inertia = o->legacy_capsule_inertia;
    return ip::make_inverted_pendulum_expert(lqr);
  };
  return e;
}

[[maybe_unused]] const bool kRegistered = add_envs("mimic.envs.inverted_pendulum", 20, {entry(false), entry(true)});

}  // namespace
}  // namespace mimic::envs::registry
