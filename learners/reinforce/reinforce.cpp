module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.learners.reinforce;
import mimic.core;
import mimic.envs.api;
import mimic.optim;
import mimic.policies;
import mimic.learners.common;

namespace mimic::learners::reinforce {

std::vector<double> returns_to_go(std::span<const double> rewards, double gamma) {
  std::vector<double> g(rewards.size());
  double next = 0.0;
  for (std::size_t t = rewards.size(); t-- > 0;) {
    next = rewards[t] + gamma * next;
    g[t] = next;
  }
  return g;
}

core::Expected<ReturnNormalization> parse_return_normalization(std::string_view name) {
  if (name == "batch") return ReturnNormalization::batch;
  if (name == "skeleton") return ReturnNormalization::skeleton;
  if (name == "none") return ReturnNormalization::none;
  return core::make_error(
      core::ErrorCode::invalid_argument,
      "return_normalization must be one of: batch, skeleton, none; got '" + std::string(name) + "'");
}

void normalize(std::span<double> values, ReturnNormalization mode) {
  if (values.empty() || mode == ReturnNormalization::none) return;
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double sq = 0.0;
  for (double v : values) sq += (v - mean) * (v - mean);
  const double sd = std::sqrt(sq / static_cast<double>(values.size()));
  // The skeleton's hint `return - return.mean()/(return.std() + EPS)` binds the division first: the
  // returns stay raw up to a small shift, so the baseline regresses onto, and the policy step weighs by,
  // returns that grow as the policy improves.
  if (mode == ReturnNormalization::skeleton) {
    const double shift = mean / (sd + 1e-9);
    for (double& v : values) v -= shift;
    return;
  }
  for (double& v : values) v = (v - mean) / (sd + 1e-9);
}

core::Expected<ReinforceResult> train_reinforce(policies::Policy& policy, policies::Policy& baseline,
                                                const envs::Env& env, const ReinforceOptions& o, core::Rng& data_rng,
                                                std::FILE* out, const IterHook& hook, Trainer* policy_external,
                                                Trainer* baseline_external) {
  const auto& spec = env.spec();
  core::check(baseline.spec().act_dim == 1 && baseline.spec().kind == policies::PolicyKind::mlp,
              "train_reinforce: the baseline must be a deterministic MLP with one output");
  std::optional<Trainer> own_policy, own_baseline;
  if (!policy_external) own_policy.emplace(policy, optim::adam(o.lr));
  if (!baseline_external) own_baseline.emplace(baseline, optim::adam(o.baseline_lr));
  Trainer& policy_trainer = policy_external ? *policy_external : *own_policy;
  Trainer& baseline_trainer = baseline_external ? *baseline_external : *own_baseline;
  ReinforceResult result;
  Transitions value_data;
  value_data.obs_dim = spec.obs_dim;
  value_data.act_dim = 1;
  std::vector<float> obs_f, act_f, weights;
  std::vector<double> b;
  for (int it = o.start_iter; it < o.num_iters; ++it) {
    RolloutOptions ro;
    ro.episodes = o.num_trajs;
    ro.episode_length = o.episode_length;
    ro.env_seed = core::mix64(o.seed, 5000 + it);
    ro.policy_seed = core::mix64(o.seed, 6000 + it);
    ro.mode = policies::ActMode::sample;
    const auto paths = rollout(env, &policy, nullptr, ro);

    double sum = 0.0;
    int max_len = 0;
    std::vector<double> g_all;
    value_data.obs.clear();
    value_data.actions.clear();
    act_f.clear();
    for (const auto& p : paths) {
      sum += p.total_reward;
      max_len = std::max(max_len, p.length);
      const auto g = returns_to_go(p.rewards, o.gamma);
      g_all.insert(g_all.end(), g.begin(), g.end());
      for (double v : p.obs) value_data.obs.push_back(static_cast<float>(v));
      for (double v : p.actions) act_f.push_back(static_cast<float>(v));
    }
    const double mean_return = sum / static_cast<double>(paths.size());
    result.mean_returns.push_back(mean_return);
    result.max_lengths.push_back(max_len);
    if (out && o.log_every > 0 && it % o.log_every == 0) {
      std::fprintf(out, "Episode: %d, reward: %s, max path length: %d\n", it, python_repr(mean_return).c_str(),
                   max_len);
    }
    normalize(g_all, o.return_normalization);
    const int n = static_cast<int>(g_all.size());
    value_data.actions.assign(g_all.begin(), g_all.end());  // float32 targets, like the torch tensors

    for (int e = 0; e < o.baseline_epochs; ++e) {
      if (n < o.baseline_batch_size) break;  // N // 64 = 0 minibatches
      auto loss = baseline_trainer.epoch(value_data, o.baseline_batch_size, data_rng);
      if (!loss) return loss.error().with_context("reinforce iteration " + std::to_string(it) + " baseline");
    }
    // The baseline after its update, treated as a constant in the policy loss.
    std::vector<double> obs_d(value_data.obs.begin(), value_data.obs.end());
    b.resize(n);
    baseline.act(obs_d, n, b, policies::ActMode::deterministic, {});
    weights.resize(n);
    for (int i = 0; i < n; ++i) weights[i] = static_cast<float>(g_all[i]) - static_cast<float>(b[i]);
    auto loss = policy_trainer.step(value_data.obs, act_f, n, weights);
    if (!loss) return loss.error().with_context("reinforce iteration " + std::to_string(it));
    if (hook) {
      if (auto ok = hook(it, mean_return, max_len, *loss); !ok) return ok.error();
    }
  }
  return result;
}

}  // namespace mimic::learners::reinforce
