module;
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.learners.common;
import mimic.core;

namespace mimic::learners {
namespace {

using T = ConfigType;

// Keys every algorithm reads: the network, the optimiser, the demonstrations and evaluation.
void add_common(std::vector<ConfigKey>& k) {
  k.push_back({"seed", T::integer, "0", "seeds weights, data order, demonstrations and evaluation (--seed)"});
  k.push_back({"hidden_dim", T::integer, "128", "width of every hidden layer"});
  k.push_back({"hidden_depth", T::integer, "2", "number of hidden layers (0 = one Linear)"});
  k.push_back({"lr", T::real, "1e-4", "Adam learning rate (constant)"});
  k.push_back({"episode_length", T::integer, "0",
               "step cap of every rollout: demonstrations, DAgger, evaluation (0 = the env's time limit)"});
  k.push_back({"normalize_obs", T::boolean, "false",
               "standardise observations with dataset mean/std (stored in the checkpoint)"});
  k.push_back({"normalize_actions", T::boolean, "false",
               "standardise actions with dataset mean/std (stored in the checkpoint)"});
  k.push_back({"log_std_min", T::real, "-5", "gaussian: lower clamp of the state-dependent log-std"});
  k.push_back({"log_std_max", T::real, "2", "gaussian: upper clamp of the state-dependent log-std"});
  k.push_back({"clamp_log_std", T::boolean, "true", "gaussian: clamp log-std to [log_std_min, log_std_max]"});
  k.push_back({"std_eps", T::real, "1e-8", "gaussian: sigma = exp(log_std) + std_eps"});
  k.push_back({"bins", T::integer, "10", "autoregressive: buckets per action dimension"});
  k.push_back(
      {"ac_margin", T::real, "0.1", "autoregressive: bounds = [min - margin, max + margin] of the expert actions"});
  k.push_back({"ar_condition", T::text, "centres",
               "autoregressive: previous dims enter as bucket 'centres' (matches sampling) or 'raw' dataset values"});
  k.push_back({"mse_reduction", T::text, "mean_all", "mlp: 'mean_all' (F.mse_loss) or 'sum_dims_mean_batch'"});
  k.push_back({"eval_episodes", T::integer, "100", "episodes of the final evaluation"});
  k.push_back({"eval_deterministic", T::boolean, "false", "evaluate with the mean/mode action instead of sampling"});
  k.push_back({"eval_success", T::text, "final",
               "success rule: 'final' (env success flag at the last state) or 'survived' (ran episode_length steps)"});
  k.push_back(
      {"eval_every", T::integer, "0", "periodic evaluation every N epochs/iterations (0 = only the final one)"});
  k.push_back({"eval_every_episodes", T::integer, "20", "episodes of each periodic evaluation"});
  k.push_back({"log_every", T::integer, "1", "print the loss line every N epochs (0 = never)"});
  k.push_back({"log_divisor", T::real, "0", "divide the epoch's summed loss by this (0 = by the batch count)"});
}

void add_demos(std::vector<ConfigKey>& k) {
  k.push_back({"expert_episodes", T::integer, "5",
               "demonstrations collected with the env's expert when no --dataset is given"});
  k.push_back(
      {"expert_mode", T::text, "", "the env's expert mode for demonstrations and labels ('' = the env's default)"});
  k.push_back({"demo_expert_reset", T::text, "episode",
               "demonstrations: the expert starts once per 'episode' (the course) or afresh at every 'state' "
               "(Markovian actions)"});
  k.push_back({"expert_carry_over", T::boolean, "false",
               "demonstrations: one expert runs through all episodes in order, never reset (the course's "
               "WaypointController; default: reset per episode)"});
  k.push_back({"batch_size", T::integer, "32", "minibatch size (the last partial batch of an epoch is dropped)"});
}

}  // namespace

bool is_one_of(std::string_view name, std::span<const std::string_view> names) {
  for (auto n : names) {
    if (n == name) return true;
  }
  return false;
}

std::string join_names(std::span<const std::string_view> names) {
  std::string out;
  for (auto n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

std::vector<ConfigKey> algo_keys(std::string_view algo) {
  std::vector<ConfigKey> k;
  add_common(k);
  if (algo == "bc") {
    add_demos(k);
    k.push_back({"num_epochs", T::integer, "500", "passes over the shuffled dataset"});
    k.push_back(
        {"num_iters", T::integer, "0", "if > 0: train this many minibatches instead of epochs (ManiSkill style)"});
  } else if (algo == "dagger") {
    add_demos(k);
    k.push_back(
        {"num_epochs", T::integer, "500", "the handout's num_epochs; epochs per iteration = int(num_epochs/10)"});
    k.push_back({"epochs_per_iter", T::integer, "-1", "epochs per DAgger iteration (-1 = int(num_epochs/10))"});
    k.push_back({"num_dagger_iters", T::integer, "10", "train / roll out / relabel / aggregate rounds"});
    k.push_back({"num_trajs_per_dagger", T::integer, "10", "learner rollouts relabelled per round"});
    k.push_back({"rollout_deterministic", T::boolean, "false", "learner rollouts use the mean/mode action"});
    k.push_back(
        {"relabel", T::text, "state",
         "'state': each visited state is labelled by a freshly started expert (Markovian labels); 'path': the "
         "expert is started once per path and tracks it (the reference; a waypoint tracker then lags the learner)"});
    k.push_back({"beta_schedule", T::text, "none",
                 "expert mixing: 'none' (beta = 0), 'linear' (min(1, (R - r)/R)) or 'exponential' (p^r)"});
    k.push_back({"beta_rounds", T::integer, "15", "R of the linear beta schedule"});
    k.push_back({"beta_p", T::real, "0.5", "p of the exponential beta schedule"});
    k.push_back({"beta_granularity", T::text, "step", "beta mixing per 'step' or per 'episode'"});
  } else if (algo == "reinforce") {
    k.push_back({"num_iters", T::integer, "100", "policy-gradient iterations"});
    k.push_back({"num_trajs", T::integer, "100", "trajectories collected per iteration"});
    k.push_back({"gamma", T::real, "0.99", "discount of the returns-to-go"});
    k.push_back({"return_normalization", T::text, "batch",
                 "returns-to-go before the baseline fit: 'batch' ((G - mean)/(population std + 1e-9)), 'skeleton' "
                 "(G - mean/(std + 1e-9), the 571 skeleton's hint as written) or 'none'"});
    k.push_back({"baseline_lr", T::real, "1e-3", "Adam learning rate of the value baseline"});
    k.push_back({"baseline_epochs", T::integer, "5", "baseline regression epochs per iteration"});
    k.push_back({"baseline_batch_size", T::integer, "64", "baseline minibatch (N // size batches, remainder dropped)"});
  } else {
    core::fail("algo_keys: unknown algo '" + std::string(algo) + "'");
  }
  // Algorithm-specific defaults of shared keys.
  for (auto& key : k) {
    if (algo == "dagger" && key.name == "lr") key.default_value = "1e-3";
    if (algo == "reinforce") {
      if (key.name == "lr") key.default_value = "1e-3";
      if (key.name == "hidden_dim") key.default_value = "64";
      if (key.name == "episode_length") key.default_value = "200";
      if (key.name == "clamp_log_std") key.default_value = "false";
      if (key.name == "std_eps") key.default_value = "0";
      if (key.name == "eval_success") key.default_value = "survived";
      if (key.name == "log_every") key.default_value = "10";
    }
  }
  return k;
}

std::vector<ConfigKey> algo_keys(std::string_view algo, const std::vector<KeyDefault>& overrides) {
  auto keys = algo_keys(algo);
  for (const auto& [name, value] : overrides) {
    bool found = false;
    for (auto& key : keys) {
      if (key.name == name) {
        key.default_value = value;
        found = true;
      }
    }
    core::check(found, "algo_keys: override of undeclared key '" + name + "'");
  }
  return keys;
}

Config make_algo_config(std::string_view algo, const std::vector<KeyDefault>& overrides) {
  return Config("algo " + std::string(algo), algo_keys(algo, overrides));
}

core::Expected<void> validate_config(const Config& c) {
  using core::ErrorCode;
  auto bad = [](std::string key, std::string why) {
    return core::make_error(ErrorCode::invalid_argument, "config key '" + key + "' " + why);
  };
  if (c.integer("episode_length") < 0) return bad("episode_length", "must be >= 0");
  for (const char* key : {"hidden_dim", "eval_episodes", "bins"}) {
    if (c.integer(key) <= 0) return bad(key, "must be positive");
  }
  if (c.integer("hidden_depth") < 0) return bad("hidden_depth", "must be >= 0");
  if (!(c.real("lr") > 0)) return bad("lr", "must be positive");
  if (c.integer("eval_every") < 0) return bad("eval_every", "must be >= 0");
  if (c.integer("eval_every_episodes") <= 0) return bad("eval_every_episodes", "must be positive");
  if (c.integer("log_every") < 0) return bad("log_every", "must be >= 0");
  if (c.real("log_std_min") > c.real("log_std_max")) return bad("log_std_min", "must be <= log_std_max");
  if (c.text("ar_condition") != "centres" && c.text("ar_condition") != "raw")
    return bad("ar_condition", "must be one of: centres, raw; got '" + c.text("ar_condition") + "'");
  if (c.text("mse_reduction") != "mean_all" && c.text("mse_reduction") != "sum_dims_mean_batch")
    return bad("mse_reduction", "must be one of: mean_all, sum_dims_mean_batch; got '" + c.text("mse_reduction") + "'");
  if (c.text("eval_success") != "final" && c.text("eval_success") != "survived")
    return bad("eval_success", "must be one of: final, survived; got '" + c.text("eval_success") + "'");
  if (c.has("batch_size") && c.integer("batch_size") <= 0) return bad("batch_size", "must be positive");
  if (c.has("expert_episodes") && c.integer("expert_episodes") < 0) return bad("expert_episodes", "must be >= 0");
  if (c.has("num_epochs") && c.integer("num_epochs") < 0) return bad("num_epochs", "must be >= 0");
  if (c.has("num_dagger_iters") && c.integer("num_dagger_iters") < 0) return bad("num_dagger_iters", "must be >= 0");
  if (c.has("num_trajs_per_dagger") && c.integer("num_trajs_per_dagger") <= 0)
    return bad("num_trajs_per_dagger", "must be positive");
  if (c.has("beta_schedule")) {
    const auto& s = c.text("beta_schedule");
    if (s != "none" && s != "linear" && s != "exponential")
      return bad("beta_schedule", "must be one of: none, linear, exponential; got '" + s + "'");
    if (c.text("relabel") != "state" && c.text("relabel") != "path")
      return bad("relabel", "must be one of: state, path; got '" + c.text("relabel") + "'");
    const auto& g = c.text("beta_granularity");
    if (g != "step" && g != "episode") return bad("beta_granularity", "must be one of: step, episode; got '" + g + "'");
    if (c.integer("beta_rounds") <= 0) return bad("beta_rounds", "must be positive");
  }
  if (c.has("demo_expert_reset") && c.text("demo_expert_reset") != "episode" && c.text("demo_expert_reset") != "state")
    return bad("demo_expert_reset", "must be one of: episode, state; got '" + c.text("demo_expert_reset") + "'");
  if (c.has("expert_carry_over") && c.boolean("expert_carry_over") && c.text("demo_expert_reset") == "state")
    return bad("expert_carry_over",
               "= true contradicts demo_expert_reset = state (an expert started afresh at every state)");
  if (c.has("return_normalization")) {
    const auto& r = c.text("return_normalization");
    if (r != "batch" && r != "skeleton" && r != "none")
      return bad("return_normalization", "must be one of: batch, skeleton, none; got '" + r + "'");
  }
  if (c.has("num_trajs") && c.integer("num_trajs") <= 0) return bad("num_trajs", "must be positive");
  if (c.has("baseline_batch_size") && c.integer("baseline_batch_size") <= 0)
    return bad("baseline_batch_size", "must be positive");
  if (c.has("gamma") && (c.real("gamma") < 0 || c.real("gamma") > 1)) return bad("gamma", "must be in [0, 1]");
  return {};
}

}  // namespace mimic::learners
