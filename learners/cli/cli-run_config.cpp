module;
#include <string>
module mimic.learners.cli;
import mimic.core;
import mimic.envs.api;
import mimic.policies;
import mimic.learners.common;

namespace mimic::learners::cli {

namespace pol = mimic::policies;

core::Expected<Config> build_run_config(const RunPlan& plan, const RunConfigFlags& f) {
  Config config = make_algo_config(plan.algo, plan.defaults);
  for (const auto& file : f.files) {
    if (auto ok = config.merge_json_file(file); !ok) return ok.error();
  }
  for (const auto& s : f.sets) {
    if (auto ok = config.assign(s); !ok) return ok.error();
  }
  if (auto ok = config.set("seed", std::to_string(f.seed)); !ok) return ok.error();
  if (f.expert_episodes >= 0) {
    if (!config.has("expert_episodes")) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              "--expert-episodes does not apply to algo " + plan.algo);
    }
    if (auto ok = config.set("expert_episodes", std::to_string(f.expert_episodes)); !ok) return ok.error();
  }
  if (auto ok = validate_config(config); !ok) return ok.error();
  return config;
}

pol::PolicySpec policy_spec_from_config(const Config& c, pol::PolicyKind kind, const envs::EnvSpec& env,
                                        const Transitions* demos) {
  pol::PolicySpec s;
  s.kind = kind;
  s.obs_dim = env.obs_dim;
  s.act_dim = env.act_dim;
  s.hidden_dim = static_cast<int>(c.integer("hidden_dim"));
  s.hidden_depth = static_cast<int>(c.integer("hidden_depth"));
  s.gaussian.clamp_log_std = c.boolean("clamp_log_std");
  s.gaussian.log_std_min = static_cast<float>(c.real("log_std_min"));
  s.gaussian.log_std_max = static_cast<float>(c.real("log_std_max"));
  s.gaussian.std_eps = static_cast<float>(c.real("std_eps"));
  s.bins = static_cast<int>(c.integer("bins"));
  s.condition = c.text("ar_condition") == "raw" ? pol::ArCondition::raw : pol::ArCondition::centres;
  s.mse_reduction =
      c.text("mse_reduction") == "mean_all" ? pol::MseReduction::mean_all : pol::MseReduction::sum_dims_mean_batch;
  if (demos && demos->size() > 0) {
    if (c.boolean("normalize_obs")) s.obs_norm = pol::fit_normalizer(demos->obs, demos->obs_dim);
    if (c.boolean("normalize_actions") && kind != pol::PolicyKind::autoregressive)
      s.act_norm = pol::fit_normalizer(demos->actions, demos->act_dim);
    if (kind == pol::PolicyKind::autoregressive)
      pol::fit_bounds(s, demos->actions, static_cast<float>(c.real("ac_margin")));
  }
  return s;
}

}  // namespace mimic::learners::cli
