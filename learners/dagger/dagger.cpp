module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>
module mimic.learners.dagger;
import mimic.core;
import mimic.envs.api;
import mimic.optim;
import mimic.policies;
import mimic.learners.common;

namespace mimic::learners::dagger {

double beta_at(const DaggerOptions& o, int round) {
  switch (o.beta_schedule) {
    case BetaSchedule::none:
      return 0.0;
    case BetaSchedule::linear:
      return std::min(1.0, std::max(0.0, static_cast<double>(o.beta_rounds - round) / o.beta_rounds));
    case BetaSchedule::exponential:
      return std::pow(o.beta_p, round);
  }
  return 0.0;
}

core::Expected<BetaSchedule> parse_beta_schedule(const std::string& name) {
  if (name == "none") return BetaSchedule::none;
  if (name == "linear") return BetaSchedule::linear;
  if (name == "exponential") return BetaSchedule::exponential;
  return core::make_error(core::ErrorCode::invalid_argument,
                          "unknown beta_schedule '" + name + "'; valid: none, linear, exponential");
}

core::Expected<DaggerResult> train_dagger(policies::Policy& policy, Transitions& data, const envs::Env& env,
                                          envs::Expert& expert, const DaggerOptions& o, core::Rng& data_rng,
                                          std::FILE* out, const RoundHook& hook, Trainer* external) {
  const auto& spec = env.spec();
  if (data.obs_dim != spec.obs_dim || data.act_dim != spec.act_dim) {
    return core::make_error(core::ErrorCode::mismatch, "dagger: data obs_dim " + std::to_string(data.obs_dim) +
                                                           " / act_dim " + std::to_string(data.act_dim) +
                                                           " != env obs_dim " + std::to_string(spec.obs_dim) +
                                                           " / act_dim " + std::to_string(spec.act_dim));
  }
  std::optional<Trainer> own;
  if (!external) own.emplace(policy, optim::adam(o.lr));
  Trainer& trainer = external ? *external : *own;
  DaggerResult result;
  for (int round = o.start_round; round < o.num_dagger_iters; ++round) {
    double last_loss = 0.0;
    for (int epoch = 0; epoch < o.epochs_per_iter; ++epoch) {
      if (data.size() < o.batch_size) {
        return core::make_error(core::ErrorCode::invalid_argument, "dagger: " + std::to_string(data.size()) +
                                                                       " samples, fewer than batch_size " +
                                                                       std::to_string(o.batch_size));
      }
      auto loss = trainer.epoch(data, o.batch_size, data_rng);
      if (!loss)
        return loss.error().with_context("dagger round " + std::to_string(round) + " epoch " + std::to_string(epoch));
      last_loss = loss->sum / loss->batches;
      if (out && o.log_every > 0 && epoch % o.log_every == 0) {
        std::fprintf(out, "[%d, %5d] loss: %s\n", epoch + 1, loss->batches, fixed(last_loss, 8).c_str());
      }
    }
    RolloutOptions ro;
    ro.episodes = o.num_trajs_per_dagger;
    ro.episode_length = o.episode_length;
    ro.env_seed = core::mix64(o.seed, 1000 + round);
    ro.policy_seed = core::mix64(o.seed, 2000 + round);
    ro.beta_seed = core::mix64(o.seed, 3000 + round);
    ro.expert_seed = core::mix64(o.seed, 4000 + round);
    ro.mode = o.rollout_deterministic ? policies::ActMode::deterministic : policies::ActMode::sample;
    ro.beta = beta_at(o, round);
    ro.beta_per_episode = o.beta_per_episode;
    ro.label = true;
    ro.fresh_labels = o.fresh_labels;
    const auto paths = rollout(env, &policy, &expert, ro);
    double sum = 0.0;
    for (const auto& p : paths) {
      data.append(p);  // observations with the expert's labels
      sum += p.total_reward;
    }
    const double avg = sum / static_cast<double>(paths.size());
    result.avg_returns.push_back(avg);
    if (out) std::fprintf(out, "Average DAgger return is %s\n", python_repr(avg).c_str());
    if (hook) {
      if (auto ok = hook(round, trainer.steps(), last_loss, avg); !ok) return ok.error();
    }
  }
  result.final_size = data.size();
  result.steps = trainer.steps();
  return result;
}

}  // namespace mimic::learners::dagger
