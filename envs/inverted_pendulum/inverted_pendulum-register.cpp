// Registers inverted-pendulum and inverted-pendulum-v4 (see mimic.envs.registry's :plugin partition). Compiled into
// mimic.envs.all through REGISTER in CMakeLists.txt, not into this module's library.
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
  e.info.family = EnvFamily::inverted_pendulum;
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
