#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

import mimic.core;
import mimic.envs.api;
import mimic.envs.reacher;

namespace rc = mimic::envs::reacher;

namespace {

const std::string kCourse = std::string(MIMIC_TESTDATA) + "/course/";

std::unique_ptr<mimic::envs::Expert> course_mlp() {
  auto mlp = rc::make_reacher_course_mlp(kCourse + "reacher_expert_policy.npz");
  if (!mlp) {
    ADD_FAILURE() << mlp.error().describe();
    return nullptr;
  }
  return std::move(*mlp);
}

// Replays the course's 5 recorded episodes from their first observation with the recorded
// actions; returns the largest |obs[0:10]| deviation over every later step.
double replay_course_episodes(bool legacy) {
  auto data = rc::read_npz(kCourse + "reacher_expert_data.npz");
  EXPECT_TRUE(data) << (data ? "" : data.error().describe());
  if (!data) return INFINITY;
  const rc::NpyArray* obs = rc::find_array(*data, "observations");
  const rc::NpyArray* act = rc::find_array(*data, "actions");
  EXPECT_TRUE(obs && act);
  if (!obs || !act) return INFINITY;
  EXPECT_EQ(obs->shape, (std::vector<std::int64_t>{5, 50, 11}));
  EXPECT_EQ(act->shape, (std::vector<std::int64_t>{5, 50, 2}));
  rc::ReacherOptions options;
  options.version = rc::Version::v4;
  options.legacy_capsule_inertia = legacy;
  auto env = rc::make_reacher(options);
  auto d = env->make_data(1);
  double worst = 0.0;
  for (int ep = 0; ep < 5; ++ep) {
    const double* o0 = &obs->values[ep * 50 * 11];
    const std::vector<double> qpos = {std::atan2(o0[2], o0[0]), std::atan2(o0[3], o0[1]), o0[4], o0[5]};
    const std::vector<double> qvel = {o0[6], o0[7], 0.0, 0.0};
    env->set_state(d, 0, qpos, qvel);
    for (int t = 0; t + 1 < 50; ++t) {
      const std::vector<double> a = {act->values[(ep * 50 + t) * 2], act->values[(ep * 50 + t) * 2 + 1]};
      env->step(d, a);
      const double* ref = &obs->values[(ep * 50 + t + 1) * 11];
      for (int k = 0; k < 10; ++k) worst = std::max(worst, std::abs(d.obs[k] - ref[k]));
    }
  }
  return worst;
}

}  // namespace

TEST(ReacherCourse, MlpReproducesTheRecordedActions) {
  auto mlp = course_mlp();
  ASSERT_TRUE(mlp);
  auto data = rc::read_npz(kCourse + "reacher_expert_data.npz");
  ASSERT_TRUE(data);
  const rc::NpyArray* obs = rc::find_array(*data, "observations");
  const rc::NpyArray* act = rc::find_array(*data, "actions");
  ASSERT_TRUE(obs && act);
  mlp->prepare(1, 0);
  double worst = 0.0;
  for (int t = 0; t < 250; ++t) {
    double a[2];
    mlp->act(0, std::span<const double>(&obs->values[t * 11], 11), a);
    for (int k = 0; k < 2; ++k) worst = std::max(worst, std::abs(a[k] - act->values[t * 2 + k]));
  }
  std::printf("course MLP vs the 250 recorded actions: max |da| = %.3g\n", worst);
  EXPECT_LE(worst, 1e-6);  // docs/environments.md §5.5: 6e-8 (the recorded actions are float32)
}

TEST(ReacherCourse, RecordedEpisodesReplayWithLegacyInertia) {
  const double legacy = replay_course_episodes(true);
  const double exact = replay_course_episodes(false);
  std::printf("course episodes replayed: max |dobs[0:10]| = %.3g with legacy inertia, %.3g with exact capsules\n",
              legacy, exact);
  EXPECT_LE(legacy, 1e-3);
}

TEST(ReacherCourse, MlpSucceedsInSeededEpisodes) {
  auto mlp = course_mlp();
  ASSERT_TRUE(mlp);
  for (const bool legacy : {false, true}) {
    rc::ReacherOptions options;
    options.version = rc::Version::v4;
    options.legacy_capsule_inertia = legacy;
    auto env = rc::make_reacher(options);
    constexpr int kEpisodes = 100;
    auto d = env->make_data(kEpisodes);
    env->reset(d, 2024);
    mlp->prepare(kEpisodes, 0);
    std::vector<double> actions(kEpisodes * 2);
    for (int t = 0; t < 50; ++t) {
      for (int i = 0; i < kEpisodes; ++i) mlp->act(i, env->obs(d, i), std::span<double>(&actions[i * 2], 2));
      env->step(d, actions);
    }
    int successes = 0;
    for (int i = 0; i < kEpisodes; ++i) {
      EXPECT_TRUE(d.truncated[i]);
      successes += d.success[i];
      EXPECT_EQ(d.success[i], d.distance[i] < 0.1 ? 1 : 0);
    }
    std::printf("course MLP on reacher-v4%s: %d / %d episodes end within 0.1\n", legacy ? " (legacy inertia)" : "",
                successes, kEpisodes);
    EXPECT_GE(successes, 97);
  }
}
