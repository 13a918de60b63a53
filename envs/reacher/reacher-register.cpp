// Registers reacher and reacher-v4 and draws them (see mimic.envs.registry's :plugin partition). Compiled into
// mimic.envs.all through REGISTER in CMakeLists.txt, not into this module's library.
#include <cmath>
#include <cstddef>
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

// Seen from above, in the colours of the Gymnasium model's geoms: the arena, the target and its
// course success radius, the two links and the fingertip. qpos = [joint0, joint1, target x, y].
class ReacherScene final : public Scene {
 public:
  [[nodiscard]] core::Expected<void> check(const EnvSpec& spec) const override {
    if (spec.nq >= 4) return {};
    return core::make_error(core::ErrorCode::mismatch,
                            "env " + spec.name + " has nq " + std::to_string(spec.nq) + ", the renderer needs 4");
  }
  [[nodiscard]] View view() const override { return {-0.36, 0.36, -0.36, 0.36}; }
  void draw(Canvas& c, const EnvSpec& spec, const EnvData& data, int i, int) override {
    constexpr Rgb kArena{0.9, 0.4, 0.6}, kLink{0.0, 0.4, 0.6}, kTip{0.0, 0.8, 0.6}, kTarget{0.9, 0.2, 0.2};
    const double* qpos = data.qpos.data() + static_cast<std::size_t>(i) * spec.nq;
    for (const double s : {-1.0, 1.0}) {
      c.capsule(-0.3, 0.3 * s, 0.3, 0.3 * s, 0.04, kArena);
      c.capsule(0.3 * s, -0.3, 0.3 * s, 0.3, 0.04, kArena);
    }
    const double tx = qpos[2], ty = qpos[3];
    c.dashed_ring(tx, ty, 0.1, kTarget);
    c.disc(tx, ty, 0.009, kTarget);
    const double a0 = qpos[0], a1 = qpos[0] + qpos[1];
    const double x1 = 0.1 * std::cos(a0), y1 = 0.1 * std::sin(a0);
    c.capsule(0, 0, x1, y1, 0.02, kLink);
    c.capsule(x1, y1, x1 + 0.1 * std::cos(a1), y1 + 0.1 * std::sin(a1), 0.02, kLink);
    c.disc(0, 0, 0.011, kArena);
    c.disc(x1 + 0.11 * std::cos(a1), y1 + 0.11 * std::sin(a1), 0.01, kTip);
  }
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
  e.info.make_scene = [] { return std::unique_ptr<Scene>(std::make_unique<ReacherScene>()); };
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
