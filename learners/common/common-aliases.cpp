module;
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.learners.common;
import mimic.core;

namespace mimic::learners {
namespace {

using core::ErrorCode;
using core::make_error;

constexpr std::string_view kMainEnvs[] = {"reacher", "pointmaze"};
constexpr std::string_view kMainTrains[] = {"behavior_cloning", "dagger"};
constexpr std::string_view kMainPolicies[] = {"gaussian", "autoregressive"};
constexpr std::string_view kTasks[] = {"behavior_cloning", "dagger", "policy_gradient"};

// CSE 579 HW1 (docs/algorithms.md §3, §4.1, §5, §8.1): stochastic evaluation, 100 runs.
std::vector<KeyDefault> table_579(std::string_view env, std::string_view algo) {
  const bool maze = env == "pointmaze-course";
  std::vector<KeyDefault> d = {
      {"hidden_dim", "128"},
      {"hidden_depth", "2"},
      {"lr", algo == "dagger" ? "1e-3" : "1e-4"},
      {"batch_size", maze ? "128" : "32"},
      {"num_epochs", maze ? "10" : "500"},
      {"episode_length", maze ? "300" : "50"},
      {"expert_episodes", maze ? "200" : "5"},
      {"eval_episodes", "100"},
      {"eval_deterministic", "false"},
      {"eval_success", "final"},
      {"log_every", "1"},
      {"log_divisor", "0"},
      {"bins", "10"},
      {"ac_margin", "0.1"},
      {"clamp_log_std", "true"},
      {"log_std_min", "-5"},
      {"log_std_max", "2"},
      {"std_eps", "1e-8"},
  };
  // The course's Reacher expert is the frozen tanh-MLP (docs/algorithms.md §4.1, docs/environments.md §5.5):
  // its gentle actions (|a| < 0.5) are what the handouts' rewards reflect; the analytic expert saturates at ±1.
  if (!maze) d.push_back({"expert_mode", "course-mlp"});
  if (algo == "dagger") {
    d.push_back({"num_dagger_iters", "10"});
    d.push_back({"num_trajs_per_dagger", "10"});
    d.push_back({"epochs_per_iter", "-1"});
    d.push_back({"rollout_deterministic", "false"});
  }
  return d;
}

// CSE 571 HW3 (docs/algorithms.md §2.1, §4.2, §7, §8.2).
std::vector<KeyDefault> table_571(std::string_view task, bool handout_preset) {
  if (task == "policy_gradient") {
    return {{"hidden_dim", "64"},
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
            {"eval_episodes", "100"},
            {"eval_deterministic", "false"},
            {"eval_success", "survived"},
            {"log_every", "10"}};
  }
  std::vector<KeyDefault> d = {{"lr", "1e-3"},
                               {"batch_size", "32"},
                               {"episode_length", "50"},
                               {"expert_episodes", "5"},
                               {"eval_episodes", "100"},
                               {"eval_deterministic", "true"},
                               {"eval_success", "final"},
                               {"mse_reduction", "mean_all"},
                               {"expert_mode", "course-mlp"}};
  if (task == "behavior_cloning") {
    d.insert(d.end(), {{"hidden_dim", "128"},
                       {"hidden_depth", "2"},
                       {"num_epochs", "500"},
                       {"log_every", "50"},
                       {"log_divisor", "10"}});
  } else {
    // The documented exception: the handout's 3 x 1000 net with 400 epochs per iteration takes about an
    // hour on one core; the alias runs the same loop with mlp(11, 256, 2, 2) and 40 epochs per iteration.
    d.insert(d.end(), {{"hidden_dim", handout_preset ? "1000" : "256"},
                       {"hidden_depth", handout_preset ? "3" : "2"},
                       {"epochs_per_iter", handout_preset ? "400" : "40"},
                       {"num_dagger_iters", "10"},
                       {"num_trajs_per_dagger", "10"},
                       {"rollout_deterministic", "true"},
                       {"log_every", "0"}});
  }
  return d;
}

core::Error unknown(std::string_view what, const std::string& value, std::span<const std::string_view> valid) {
  return make_error(ErrorCode::invalid_argument,
                    "unknown " + std::string(what) + " '" + value + "'; valid: " + join_names(valid));
}

core::Expected<void> check_preset(const std::string& preset) {
  if (preset.empty() || preset == "handout") return {};
  constexpr std::string_view kPresets[] = {"handout"};
  return unknown("preset", preset, kPresets);
}

}  // namespace

std::string handout_checkpoint_name(const std::string& policy, const std::string& env, const std::string& train) {
  return policy + "_" + env + "_" + train + "_final";
}

core::Expected<RunPlan> resolve_main(const MainArgs& a) {
  if (auto ok = check_preset(a.preset); !ok) return ok.error();
  RunPlan plan;
  if (!a.task.empty()) {
    if (!is_one_of(a.task, kTasks)) return unknown("task", a.task, kTasks);
    if (!a.env.empty() || !a.train.empty() || !a.policy.empty()) {
      return make_error(ErrorCode::invalid_argument,
                        "--task selects the second assignment; it takes no --env, --train or --policy");
    }
    plan.course = "571";
    if (a.task == "policy_gradient") {
      plan = {"inverted-pendulum-v4", "reinforce", "gaussian", table_571(a.task, false), "pg_final", "pg", "571"};
    } else {
      const bool dagger = a.task == "dagger";
      plan = {"reacher-v4",
              dagger ? "dagger" : "bc",
              "mlp",
              table_571(a.task, a.preset == "handout"),
              dagger ? "dagger_final" : "bc_final",
              dagger ? "dagger" : "bc",
              "571"};
    }
    if (a.preset == "handout" && a.task != "dagger") {
      return make_error(ErrorCode::invalid_argument, "--preset handout applies only to --task dagger");
    }
    return plan;
  }
  if (a.env.empty())
    return make_error(ErrorCode::invalid_argument, "mimic main needs --env (reacher, pointmaze) or --task");
  if (!is_one_of(a.env, kMainEnvs)) return unknown("env", a.env, kMainEnvs);
  const std::string train = a.train.empty() ? "behavior_cloning" : a.train;
  if (!is_one_of(train, kMainTrains)) return unknown("train", train, kMainTrains);
  const std::string policy = a.policy.empty() ? "gaussian" : a.policy;
  if (!is_one_of(policy, kMainPolicies)) return unknown("policy", policy, kMainPolicies);
  if (a.preset == "handout")
    return make_error(ErrorCode::invalid_argument, "--preset handout applies only to --task dagger");
  plan.env = a.env == "reacher" ? "reacher-v4" : "pointmaze-course";
  plan.algo = train == "dagger" ? "dagger" : "bc";
  plan.policy = policy;
  plan.defaults = table_579(plan.env, plan.algo);
  plan.handout_checkpoint = handout_checkpoint_name(policy, a.env, train);
  plan.run_name = policy + "_" + a.env + "_" + train;
  plan.course = "579";
  return plan;
}

core::Expected<RunPlan> resolve_train(const std::string& env, const std::string& algo, const std::string& policy,
                                      const std::string& preset) {
  if (!is_one_of(algo, kAlgos)) return unknown("algo", algo, kAlgos);
  if (!is_one_of(policy, kPolicies)) return unknown("policy", policy, kPolicies);
  if (auto ok = check_preset(preset); !ok) return ok.error();
  if (algo == "reinforce" && policy != "gaussian") {
    return make_error(ErrorCode::invalid_argument, "algo reinforce needs --policy gaussian, got '" + policy + "'");
  }
  RunPlan plan{env, algo, policy, {}, "", env + "_" + algo + "_" + policy, ""};
  const bool course_579_env = env == "reacher-v4" || env == "pointmaze-course";
  if (course_579_env && algo != "reinforce" && policy != "mlp") {
    plan.defaults = table_579(env, algo);
    plan.course = "579";
  } else if (env == "reacher-v4" && policy == "mlp" && algo != "reinforce") {
    plan.defaults = table_571(algo == "dagger" ? "dagger" : "behavior_cloning", preset == "handout");
    plan.course = "571";
  } else if (env == "inverted-pendulum-v4" && algo == "reinforce") {
    plan.defaults = table_571("policy_gradient", false);
    plan.course = "571";
  }
  if (preset == "handout" && !(plan.course == "571" && algo == "dagger")) {
    return make_error(ErrorCode::invalid_argument,
                      "--preset handout applies only to DAgger with --policy mlp on reacher-v4");
  }
  return plan;
}

}  // namespace mimic::learners
