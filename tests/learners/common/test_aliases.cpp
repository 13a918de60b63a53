#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>
import mimic.core;
import mimic.learners.common;

using mimic::learners::Config;
using mimic::learners::MainArgs;
using mimic::learners::make_algo_config;
using mimic::learners::resolve_main;
using mimic::learners::resolve_train;
using mimic::learners::RunPlan;

namespace {

Config resolved(const RunPlan& plan) { return make_algo_config(plan.algo, plan.defaults); }

// The expected values are written out from docs/algorithms.md (§2.1, §3, §4.1, §4.2, §5, §7, §8.1, §8.2)
// rather than from the alias table, so a typo in the table fails here.
void expect_values(const Config& c, const std::map<std::string, std::string>& want) {
  for (const auto& [key, value] : want) {
    SCOPED_TRACE(key);
    ASSERT_TRUE(c.has(key));
    Config probe = c;  // canonicalise the expected text through the same parser
    ASSERT_TRUE(probe.set(key, value));
    EXPECT_EQ(probe.to_json(), c.to_json()) << key << " expected " << value;
  }
}

}  // namespace

TEST(Aliases, ReacherGaussianBcIs579Table) {
  auto plan = resolve_main({"reacher", "behavior_cloning", "gaussian", "", ""});
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->env, "reacher-v4");
  EXPECT_EQ(plan->algo, "bc");
  EXPECT_EQ(plan->policy, "gaussian");
  EXPECT_EQ(plan->handout_checkpoint, "gaussian_reacher_behavior_cloning_final");
  expect_values(resolved(*plan), {{"num_epochs", "500"},
                                  {"batch_size", "32"},
                                  {"lr", "0.0001"},
                                  {"hidden_dim", "128"},
                                  {"hidden_depth", "2"},
                                  {"episode_length", "50"},
                                  {"eval_episodes", "100"},
                                  {"eval_deterministic", "false"},
                                  {"expert_episodes", "5"},
                                  {"clamp_log_std", "true"},
                                  {"log_std_min", "-5"},
                                  {"log_std_max", "2"},
                                  {"std_eps", "1e-8"},
                                  {"normalize_obs", "false"},
                                  {"normalize_actions", "false"},
                                  {"seed", "0"},
                                  {"log_every", "1"},
                                  {"expert_mode", "course-mlp"}});
}

TEST(Aliases, PointmazeBcAndAutoregressive) {
  for (std::string policy : {"gaussian", "autoregressive"}) {
    auto plan = resolve_main({"pointmaze", "behavior_cloning", policy, "", ""});
    ASSERT_TRUE(plan);
    EXPECT_EQ(plan->env, "pointmaze-course");
    EXPECT_EQ(plan->handout_checkpoint, policy + "_pointmaze_behavior_cloning_final");
    expect_values(resolved(*plan), {{"num_epochs", "10"},
                                    {"batch_size", "128"},
                                    {"lr", "1e-4"},
                                    {"episode_length", "300"},
                                    {"eval_episodes", "100"},
                                    {"eval_deterministic", "false"},
                                    {"expert_episodes", "200"},
                                    {"bins", "10"},
                                    {"ac_margin", "0.1"},
                                    {"ar_condition", "centres"}});
  }
}

TEST(Aliases, DaggerLoops579) {
  auto reacher = resolve_main({"reacher", "dagger", "gaussian", "", ""});
  ASSERT_TRUE(reacher);
  EXPECT_EQ(reacher->algo, "dagger");
  Config c = resolved(*reacher);
  expect_values(c, {{"lr", "1e-3"},
                    {"num_dagger_iters", "10"},
                    {"num_trajs_per_dagger", "10"},
                    {"batch_size", "32"},
                    {"num_epochs", "500"},
                    {"epochs_per_iter", "-1"},
                    {"rollout_deterministic", "false"},
                    {"beta_schedule", "none"},
                    {"episode_length", "50"},
                    {"eval_deterministic", "false"}});
  auto maze = resolve_main({"pointmaze", "dagger", "autoregressive", "", ""});
  ASSERT_TRUE(maze);
  expect_values(resolved(*maze),
                {{"num_epochs", "10"}, {"batch_size", "128"}, {"episode_length", "300"}, {"expert_episodes", "200"}});
}

TEST(Aliases, Task571) {
  auto bc = resolve_main({"", "", "", "behavior_cloning", ""});
  ASSERT_TRUE(bc);
  EXPECT_EQ(bc->env, "reacher-v4");
  EXPECT_EQ(bc->policy, "mlp");
  EXPECT_EQ(bc->handout_checkpoint, "bc_final");
  expect_values(resolved(*bc), {{"hidden_dim", "128"},
                                {"hidden_depth", "2"},
                                {"lr", "1e-3"},
                                {"num_epochs", "500"},
                                {"batch_size", "32"},
                                {"eval_deterministic", "true"},
                                {"eval_episodes", "100"},
                                {"episode_length", "50"},
                                {"log_every", "50"},
                                {"log_divisor", "10"},
                                {"expert_mode", "course-mlp"}});
  auto dagger = resolve_main({"", "", "", "dagger", ""});
  ASSERT_TRUE(dagger);
  EXPECT_EQ(dagger->handout_checkpoint, "dagger_final");
  expect_values(resolved(*dagger), {{"hidden_dim", "256"},
                                    {"hidden_depth", "2"},
                                    {"epochs_per_iter", "40"},
                                    {"rollout_deterministic", "true"},
                                    {"eval_deterministic", "true"}});
  auto exact = resolve_main({"", "", "", "dagger", "handout"});
  ASSERT_TRUE(exact);
  expect_values(resolved(*exact), {{"hidden_dim", "1000"}, {"hidden_depth", "3"}, {"epochs_per_iter", "400"}});
  auto pg = resolve_main({"", "", "", "policy_gradient", ""});
  ASSERT_TRUE(pg);
  EXPECT_EQ(pg->env, "inverted-pendulum-v4");
  EXPECT_EQ(pg->algo, "reinforce");
  EXPECT_EQ(pg->handout_checkpoint, "pg_final");
  expect_values(resolved(*pg), {{"hidden_dim", "64"},
                                {"hidden_depth", "2"},
                                {"lr", "1e-3"},
                                {"baseline_lr", "1e-3"},
                                {"num_iters", "100"},
                                {"num_trajs", "100"},
                                {"episode_length", "200"},
                                {"gamma", "0.99"},
                                {"return_normalization", "batch"},
                                {"baseline_epochs", "5"},
                                {"baseline_batch_size", "64"},
                                {"clamp_log_std", "false"},
                                {"std_eps", "0"},
                                {"eval_deterministic", "false"},
                                {"eval_success", "survived"},
                                {"eval_episodes", "100"},
                                {"log_every", "10"}});
}

TEST(Aliases, TrainMatchesMainForCourseSettings) {
  auto a = resolve_main({"reacher", "dagger", "gaussian", "", ""});
  auto b = resolve_train("reacher-v4", "dagger", "gaussian");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(resolved(*a).to_json(), resolved(*b).to_json());
  auto generic = resolve_train("reacher", "bc", "gaussian");
  ASSERT_TRUE(generic);
  EXPECT_TRUE(generic->course.empty());
}

TEST(Aliases, BadInputListsValidValues) {
  auto env = resolve_main({"cartpole", "", "", "", ""});
  ASSERT_FALSE(env);
  EXPECT_EQ(env.error().describe(), "unknown env 'cartpole'; valid: reacher, pointmaze");
  auto task = resolve_main({"", "", "", "ppo", ""});
  ASSERT_FALSE(task);
  EXPECT_EQ(task.error().describe(), "unknown task 'ppo'; valid: behavior_cloning, dagger, policy_gradient");
  auto algo = resolve_train("reacher-v4", "sac", "mlp");
  ASSERT_FALSE(algo);
  EXPECT_EQ(algo.error().describe(), "unknown algo 'sac'; valid: bc, dagger, reinforce");
  EXPECT_FALSE(resolve_main({"", "", "", "behavior_cloning", "handout"}));
}

TEST(Keys, HelpConfigListsEveryKeyWithDefault) {
  for (std::string algo : {"bc", "dagger", "reinforce"}) {
    Config c = make_algo_config(algo);
    const std::string text = c.describe();
    for (const auto& key : mimic::learners::algo_keys(algo)) {
      EXPECT_NE(text.find(key.name + " ("), std::string::npos) << algo << " " << key.name;
    }
    EXPECT_TRUE(mimic::learners::validate_config(c)) << algo;
  }
  Config c = make_algo_config("dagger");
  ASSERT_TRUE(c.set("beta_schedule", "cosine"));
  auto bad = mimic::learners::validate_config(c);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().describe().find("beta_schedule"), std::string::npos);
}
