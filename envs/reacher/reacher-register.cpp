// Registers reacher and reacher-v4 (see mimic.envs.registry's :plugin partition). Compiled into
// mimic.envs.all through REGISTER in CMakeLists.txt, not into this module's library.
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.reacher;
import mimic.envs.registry;

namespace mimic::envs::registry {
namespace {

// The course's expert network ships in the repository's test data (PROVENANCE.md); the path
// is baked in at build time and can be overridden with expert_npz=PATH.
constexpr const char* kCourseMlpNpz = MIMIC_SOURCE_DIR "/tests/testdata/course/reacher_expert_policy.npz";

struct Parsed {
  reacher::ReacherOptions env;
  std::string npz = kCourseMlpNpz;
};

core::Expected<Parsed> parse(const EnvInfo& info, const EnvOptions& options, bool v4) {
  auto kv = parse_params(info, options.params);
  if (!kv) return kv.error();
  Parsed p;
  p.env.version = v4 ? reacher::Version::v4 : reacher::Version::v5;
  if (options.max_steps > 0) p.env.max_steps = options.max_steps;
  for (const auto& [key, value] : *kv) {
    if (key == "expert_npz") {
      p.npz = value;
      continue;
    }
    if (key == "legacy_capsule_inertia") {
      auto b = param_bool(info, key, value);
      if (!b) return b.error();
      p.env.legacy_capsule_inertia = *b;
      continue;
    }
    auto x = param_double(info, key, value);
    if (!x) return x.error();
    (key == "reward_dist_weight" ? p.env.reward_dist_weight : p.env.reward_control_weight) = *x;
  }
  return p;
}

Entry entry(bool v4) {
  Entry e;
  e.info.name = v4 ? "reacher-v4" : "reacher";
  e.info.summary = v4 ? "Gymnasium Reacher-v4 (11-D obs, pre-step reward; the course layout), 50 steps"
                      : "Gymnasium Reacher-v5 (10-D obs, post-step reward), 50 steps";
  e.info.family = EnvFamily::reacher;
  e.info.expert_modes = {"analytic", "course-mlp"};
  e.info.params = {"legacy_capsule_inertia=0|1", "expert_npz=PATH"};
  if (!v4) {
    e.info.params.push_back("reward_dist_weight=X");
    e.info.params.push_back("reward_control_weight=X");
  }
  const EnvInfo info = e.info;
  e.make_env = [info, v4](const EnvOptions& options) -> core::Expected<std::unique_ptr<Env>> {
    auto p = parse(info, options, v4);
    if (!p) return p.error();
    return reacher::make_reacher(p->env);
  };
  e.make_expert = [info, v4](std::string_view mode, const EnvOptions& options,
                             double noise) -> core::Expected<std::unique_ptr<Expert>> {
    auto p = parse(info, options, v4);
    if (!p) return p.error();
    if (mode == "course-mlp") return reacher::make_reacher_course_mlp(p->npz, noise);
    reacher::ReacherExpertOptions expert;
    expert.noise_std = noise;
    return reacher::make_reacher_expert(expert);
  };
  return e;
}

[[maybe_unused]] const bool kRegistered = add_envs("mimic.envs.reacher", 10, {entry(false), entry(true)});

}  // namespace
}  // namespace mimic::envs::registry
