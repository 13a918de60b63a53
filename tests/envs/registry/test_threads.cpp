#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <thread>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;

namespace envs = mimic::envs;
namespace reg = mimic::envs::registry;

namespace {

constexpr int kEnvs = 8, kSlices = 4, kSteps = 120;

// Every step's actions for every env, drawn once so that both runs act alike.
std::vector<std::vector<double>> action_plan(const envs::EnvSpec& spec) {
  mimic::core::Rng rng(17);
  std::vector<std::vector<double>> plan(kSteps, std::vector<double>(static_cast<std::size_t>(kEnvs) * spec.act_dim));
  for (auto& a : plan) envs::random_actions(spec, rng, a, 1.5);  // beyond the box too: the env clamps
  return plan;
}

std::vector<double> rows(const std::vector<double>& a, int begin, int count, int width) {
  return {a.begin() + begin * width, a.begin() + (begin + count) * width};
}

// Checks every per-env array of `one` against the slices stepped on their own threads.
void expect_same(const envs::EnvData& one, const envs::EnvData& merged, const std::string& what) {
  EXPECT_EQ(one.qpos, merged.qpos) << what;
  EXPECT_EQ(one.qvel, merged.qvel) << what;
  EXPECT_EQ(one.aux, merged.aux) << what;
  EXPECT_EQ(one.obs, merged.obs) << what;
  EXPECT_EQ(one.final_obs, merged.final_obs) << what;
  EXPECT_EQ(one.reward, merged.reward) << what;
  EXPECT_EQ(one.reward_terms, merged.reward_terms) << what;
  EXPECT_EQ(one.terminated, merged.terminated) << what;
  EXPECT_EQ(one.truncated, merged.truncated) << what;
  EXPECT_EQ(one.success, merged.success) << what;
  EXPECT_EQ(one.distance, merged.distance) << what;
  EXPECT_EQ(one.elapsed, merged.elapsed) << what;
}

}  // namespace

// docs/design.md §3 item 5: all mutable simulation state is in EnvData, so one Env steps
// separate slices of a batch on separate threads without locks and gets, bitwise, what one
// thread gets stepping the whole batch (auto-reset included).
TEST(EnvThreads, SlicesSteppedOnSeveralThreadsMatchOneThreadForEveryEnv) {
  for (const std::string& name : reg::env_names()) {
    reg::EnvOptions options;
    options.max_steps = 40;
    auto made = reg::make_env(name, options);
    ASSERT_TRUE(made.has_value()) << name;
    const envs::Env& env = **made;
    const envs::EnvSpec& spec = env.spec();
    const auto plan = action_plan(spec);

    envs::EnvData one = env.make_data(kEnvs);
    one.auto_reset = true;
    env.reset(one, 2024);
    std::vector<envs::EnvData> parts;
    constexpr int kPer = kEnvs / kSlices;
    for (int s = 0; s < kSlices; ++s) parts.push_back(envs::slice(one, s * kPer, kPer));

    int ends = 0;
    for (const auto& a : plan) {
      env.step(one, a);
      for (int i = 0; i < kEnvs; ++i) ends += (one.terminated[i] || one.truncated[i]) ? 1 : 0;
    }
    std::vector<std::thread> threads;
    for (int s = 0; s < kSlices; ++s) {
      threads.emplace_back([&, s] {
        for (const auto& a : plan) env.step(parts[s], rows(a, s * kPer, kPer, spec.act_dim));
      });
    }
    for (auto& t : threads) t.join();

    envs::EnvData merged = env.make_data(kEnvs);
    for (int s = 0; s < kSlices; ++s) envs::assign_slice(merged, s * kPer, parts[s]);
    expect_same(one, merged, name);
    EXPECT_GE(ends, kEnvs) << name << ": the run should cross episode ends (auto-reset)";
  }
}
