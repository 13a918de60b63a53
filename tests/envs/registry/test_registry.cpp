#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;

namespace envs = mimic::envs;
namespace reg = mimic::envs::registry;

namespace {

// The full list in the issue's order; a build lists the prefix whose modules exist.
const std::vector<std::string> kAll = {
    "reacher",          "reacher-v4",      "inverted-pendulum", "inverted-pendulum-v4", "pointmaze-umaze",
    "pointmaze-medium", "pointmaze-large", "pointmaze-open",    "pointmaze-course"};

bool listed(const std::string& name) {
  const auto names = reg::env_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

// Self-registering units are what a linker drops first: every env module of the build that
// declares REGISTER must have added its names to this binary, in the documented order.
TEST(Registry, EveryRegisteringEnvModuleOfTheBuildReachedTheBinary) {
  std::vector<std::string> expected;
  const std::string list = MIMIC_REGISTERED_ENVS;
  for (std::size_t at = 0; at < list.size();) {
    const std::size_t comma = std::min(list.find(',', at), list.size());
    expected.push_back(list.substr(at, comma - at));
    at = comma + 1;
  }
  ASSERT_FALSE(expected.empty()) << "no env module declares REGISTER";
  std::vector<std::string> got = reg::registered_modules();
  std::sort(expected.begin(), expected.end());
  std::vector<std::string> sorted = got;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, expected);
  // Listing order comes from each module's order key, not from static initialisation.
  const std::vector<std::string> first = {"mimic.envs.reacher", "mimic.envs.inverted_pendulum",
                                          "mimic.envs.point_maze"};
  ASSERT_GE(got.size(), first.size());
  EXPECT_EQ(std::vector<std::string>(got.begin(), got.begin() + 3), first);
  EXPECT_EQ(reg::env_names().front(), "reacher");
}

TEST(Registry, ANameRegisteredTwiceAborts) {
  reg::Entry dup;
  dup.info.name = "reacher";
  EXPECT_DEATH(reg::add_envs("mimic.envs.test_duplicate", 99, {dup}),
               "env 'reacher' is registered by both mimic.envs.reacher and mimic.envs.test_duplicate");
}

TEST(Registry, EveryListedNameIsARealEnvWithItsOwnName) {
  for (const std::string& name : reg::env_names()) {
    // The issue's names, plus the point-maze module's -dense and diverse-map variants.
    EXPECT_TRUE(std::find(kAll.begin(), kAll.end(), name) != kAll.end() || name.starts_with("pointmaze-")) << name;
    auto env = reg::make_env(name);
    ASSERT_TRUE(env.has_value()) << name << ": " << env.error().describe();
    const envs::EnvSpec& s = (*env)->spec();
    EXPECT_EQ(s.name, name);
    EXPECT_GT(s.obs_dim, 0);
    EXPECT_EQ(s.act_low.size(), static_cast<std::size_t>(s.act_dim));
    EXPECT_GT(s.render_fps, 0) << name;
    auto d = (*env)->make_data(2);
    (*env)->reset(d, 1);
    for (const double x : d.obs) EXPECT_TRUE(std::isfinite(x));
  }
}

TEST(Registry, EveryIssueEnvOfABuiltModuleIsListed) {
  const auto names = reg::env_names();
  const bool reacher = listed("reacher"), pendulum = listed("inverted-pendulum"), maze = listed("pointmaze-umaze");
  for (const std::string& name : kAll) {
    const bool built = name.starts_with("reacher") ? reacher : name.starts_with("inverted") ? pendulum : maze;
    EXPECT_EQ(listed(name), built) << name;
  }
}

TEST(Registry, MazeEnvsCarryTheirGoalRoutesAndDrawing) {
  if (!listed("pointmaze-course")) GTEST_SKIP() << "envs.point_maze not built";
  auto info = reg::env_info("pointmaze-course");
  ASSERT_TRUE(info.has_value());
  ASSERT_TRUE(static_cast<bool>(info->make_scene));
  ASSERT_TRUE(static_cast<bool>(info->route_label));
  auto env = reg::make_env("pointmaze-course");
  auto d = (*env)->make_data(1);
  (*env)->reset(d, 0);
  EXPECT_EQ(d.aux[static_cast<std::size_t>(info->goal_offset)], -2.0);
  EXPECT_EQ(d.aux[static_cast<std::size_t>(info->goal_offset) + 1], 2.0);
  auto v3 = reg::env_info("pointmaze-umaze");
  ASSERT_TRUE(v3.has_value());
  int cols = 0;
  for (const auto& part : v3->obs_layout) cols += part.dim;
  EXPECT_EQ(cols, (*reg::make_env("pointmaze-umaze"))->spec().obs_dim);
}

TEST(Registry, UnknownEnvNamesTheValidOnes) {
  const auto env = reg::make_env("X");
  ASSERT_FALSE(env.has_value());
  const std::string msg = env.error().describe();
  EXPECT_EQ(msg.rfind("unknown env 'X'; valid: ", 0), 0u) << msg;
  for (const std::string& name : reg::env_names()) EXPECT_NE(msg.find(name), std::string::npos);
  EXPECT_FALSE(reg::env_info("X").has_value());
  EXPECT_FALSE(reg::make_expert("X").has_value());
}

TEST(Registry, MaxStepsOverridesTheCapAndBadOptionsAreErrors) {
  if (!listed("inverted-pendulum-v4")) GTEST_SKIP() << "envs.inverted_pendulum not built";
  auto env = reg::make_env("inverted-pendulum-v4", reg::EnvOptions{200, {}});
  ASSERT_TRUE(env.has_value());
  EXPECT_EQ((*env)->spec().max_steps, 200);
  auto bad = reg::make_env("inverted-pendulum-v4", reg::EnvOptions{0, {"gravity=3"}});
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().describe(),
            "unknown option 'gravity=3' for env inverted-pendulum-v4; valid: legacy_capsule_inertia=0|1, "
            "reset_noise_scale=X");
  auto bad_value = reg::make_env("inverted-pendulum-v4", reg::EnvOptions{0, {"legacy_capsule_inertia=maybe"}});
  ASSERT_FALSE(bad_value.has_value());
  EXPECT_NE(bad_value.error().describe().find("expected 0, 1, true or false"), std::string::npos);
  EXPECT_FALSE(reg::make_env("inverted-pendulum-v4", reg::EnvOptions{-1, {}}).has_value());
}

TEST(Registry, ExpertModesAreValidatedAndExpertsAct) {
  for (const std::string& name : reg::env_names()) {
    auto info = reg::env_info(name);
    ASSERT_TRUE(info.has_value());
    const auto bad = reg::make_expert(name, reg::ExpertOptions{"telepathy", 0.0});
    ASSERT_FALSE(bad.has_value());
    EXPECT_NE(bad.error().describe().find("unknown expert mode 'telepathy' for env " + name + "; valid: "),
              std::string::npos);
    EXPECT_FALSE(reg::make_expert(name, reg::ExpertOptions{"", -1.0}).has_value());
    auto env = reg::make_env(name);
    ASSERT_TRUE(env.has_value());
    for (const std::string& mode : info->expert_modes) {
      auto expert = reg::make_expert(name, reg::ExpertOptions{mode, 0.0});
      ASSERT_TRUE(expert.has_value()) << name << "/" << mode << ": " << expert.error().describe();
      auto d = (*env)->make_data(1);
      (*env)->reset(d, 3);
      (*expert)->prepare(1, 3);
      (*expert)->begin_episode(0, (*env)->obs(d, 0));
      std::vector<double> a(static_cast<std::size_t>((*env)->spec().act_dim), 99.0);
      (*expert)->act(0, (*env)->obs(d, 0), a);
      for (const double x : a) EXPECT_TRUE(std::isfinite(x) && x != 99.0) << name << "/" << mode;
    }
  }
}

TEST(Registry, NoiseChangesActionsReproduciblyBySeed) {
  for (const std::string& name : reg::env_names()) {
    auto env = reg::make_env(name);
    ASSERT_TRUE(env.has_value());
    auto d = (*env)->make_data(1);
    (*env)->reset(d, 5);
    auto act = [&](double sigma, std::uint64_t seed) {
      auto e = reg::make_expert(name, reg::ExpertOptions{"", sigma});
      EXPECT_TRUE(e.has_value());
      (*e)->prepare(1, seed);
      (*e)->begin_episode(0, (*env)->obs(d, 0));
      std::vector<double> a(static_cast<std::size_t>((*env)->spec().act_dim));
      (*e)->act(0, (*env)->obs(d, 0), a);
      return a;
    };
    EXPECT_EQ(act(0.3, 1), act(0.3, 1)) << name;
    EXPECT_NE(act(0.3, 1), act(0.3, 2)) << name;
    EXPECT_NE(act(0.3, 1), act(0.0, 1)) << name;
  }
}

TEST(Registry, AddedNoiseIsClippedToTheActionBox) {
  class Zero final : public envs::Expert {
    void prepare(int, std::uint64_t) override {}
    void begin_episode(int, std::span<const double>) override {}
    void act(int, std::span<const double>, std::span<double> a) override { std::fill(a.begin(), a.end(), 0.0); }
  };
  envs::EnvSpec spec;
  spec.act_dim = 2;
  spec.act_low = {-0.5, -1};
  spec.act_high = {0.5, 1};
  auto noisy = reg::add_action_noise(std::make_unique<Zero>(), spec, 10.0);
  noisy->prepare(2, 9);
  std::vector<double> a(2), b(2);
  int clipped = 0;
  for (int k = 0; k < 50; ++k) {
    noisy->act(k % 2, {}, a);
    EXPECT_LE(std::abs(a[0]), 0.5);
    EXPECT_LE(std::abs(a[1]), 1.0);
    clipped += std::abs(a[0]) == 0.5;
  }
  EXPECT_GT(clipped, 10);
}

// Every env of the build brings its drawing hook, and its scene accepts the state layout of the
// env it came with (mimic render and --video work for every listed name).
TEST(Registry, EveryEnvDrawsItself) {
  for (const std::string& name : reg::env_names()) {
    auto info = reg::env_info(name);
    ASSERT_TRUE(info.has_value()) << name;
    ASSERT_TRUE(static_cast<bool>(info->make_scene)) << name;
    auto env = reg::make_env(name);
    ASSERT_TRUE(env.has_value()) << name;
    EXPECT_TRUE(info->make_scene()->check((*env)->spec()).has_value()) << name;
  }
}
