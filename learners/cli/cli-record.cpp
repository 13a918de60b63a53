module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>
module mimic.learners.cli;
import mimic.core;
import mimic.data;
import mimic.envs.api;
import mimic.envs.registry;

namespace mimic::learners::cli {
namespace {

// Appends `values` as one row of an info column.
void push_row(data::InfoColumn& column, std::span<const double> values) {
  column.values.insert(column.values.end(), values.begin(), values.end());
  column.rows += 1;
}

data::InfoColumn column(std::int64_t dim) {
  data::InfoColumn c;
  c.dim = dim;
  c.dtype = data::Scalar::f64;
  return c;
}

std::span<const double> row(const std::vector<double>& v, std::int64_t r, std::int64_t dim) {
  return std::span<const double>(v).subspan(static_cast<std::size_t>(r * dim), static_cast<std::size_t>(dim));
}

}  // namespace

data::Dataset collect_dataset(const envs::Env& env, envs::Expert* expert, const envs::registry::EnvInfo& info,
                              const CollectOptions& options) {
  const envs::EnvSpec& spec = env.spec();
  data::Dataset ds;
  ds.final_observation = true;
  data::Metadata& m = ds.meta;
  m.env_name = spec.name;
  m.algorithm = options.algorithm;
  m.source = "mimic collect";
  m.obs_dim = spec.obs_dim;
  m.act_dim = spec.act_dim;
  m.seed = static_cast<std::int64_t>(options.seed);
  m.obs_dtype = data::Scalar::f64;
  m.action_dtype = data::Scalar::f32;
  m.action_low = spec.act_low;
  m.action_high = spec.act_high;
  m.extra["max_episode_steps"] = std::to_string(spec.max_steps);
  // Dict-observation envs are stored as Minari stores them: a group of one dataset per key.
  for (const auto& part : info.obs_layout) m.obs_keys.push_back({part.name, part.dim});

  const bool goal = info.goal_offset >= 0;
  envs::EnvData d = env.make_data(1);
  std::vector<double> action(static_cast<std::size_t>(spec.act_dim));
  // Random actions have their own stream, apart from the env's reset stream.
  core::Rng action_rng(core::mix64(options.seed, 0x636f6c6c656374ull));  // "collect"
  if (expert) expert->prepare(1, options.seed);
  const auto record_state = [&](data::Episode& ep) {
    push_row(ep.infos["qpos"], std::span<const double>(d.qpos).first(static_cast<std::size_t>(spec.nq)));
    push_row(ep.infos["qvel"], std::span<const double>(d.qvel).first(static_cast<std::size_t>(spec.nv)));
    if (goal)
      push_row(ep.infos["goal"], std::span<const double>(d.aux).subspan(static_cast<std::size_t>(info.goal_offset), 2));
    ep.success.push_back(d.success[0]);
    const auto obs = env.obs(d, 0);
    ep.observations.insert(ep.observations.end(), obs.begin(), obs.end());
  };
  for (int k = 0; k < options.episodes; ++k) {
    data::Episode ep;
    ep.id = k;
    if (k == 0) {
      env.reset(d, options.seed);
      ep.seed = static_cast<std::int64_t>(options.seed);
    } else {
      env.reset_env(d, 0);
    }
    ep.infos["qpos"] = column(spec.nq);
    ep.infos["qvel"] = column(spec.nv);
    if (goal) ep.infos["goal"] = column(2);
    record_state(ep);
    if (expert) expert->begin_episode(0, env.obs(d, 0));
    while (true) {
      if (expert) {
        expert->act(0, env.obs(d, 0), action);
      } else {
        envs::random_actions(spec, action_rng, action);
      }
      for (double& a : action) a = static_cast<double>(static_cast<float>(a));
      env.step(d, action);
      ep.actions.insert(ep.actions.end(), action.begin(), action.end());
      ep.rewards.push_back(d.reward[0]);
      ep.terminations.push_back(d.terminated[0]);
      ep.truncations.push_back(d.truncated[0]);
      record_state(ep);
      if (d.terminated[0] || d.truncated[0]) break;
    }
    if (info.route_label) ep.labels["route"] = info.route_label(ep.observations, spec.obs_dim);
    ds.episodes.push_back(std::move(ep));
  }
  return ds;
}

data::ReadOptions read_options_for(const envs::registry::EnvInfo& info) {
  data::ReadOptions o;
  for (const auto& part : info.obs_layout) o.obs_keys.push_back(part.name);
  return o;
}

core::Expected<ReplayReport> replay_episode(const envs::Env& env, const envs::registry::EnvInfo& info,
                                            const data::Dataset& dataset, std::size_t episode) {
  const envs::EnvSpec& spec = env.spec();
  const std::string where = "episode " + std::to_string(episode);
  auto bad = [&](const std::string& what) {
    return core::make_error(core::ErrorCode::mismatch, what).with_context(where);
  };
  if (episode >= dataset.episodes.size()) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "episode " + std::to_string(episode) + " out of range; the dataset has " +
                                std::to_string(dataset.episodes.size()) + " (valid: 0.." +
                                std::to_string(static_cast<long long>(dataset.episodes.size()) - 1) + ")");
  }
  const data::Episode& ep = dataset.episodes[episode];
  const std::int64_t n = ep.n_steps();
  const auto find = [&](const char* key, std::int64_t dim) -> const data::InfoColumn* {
    const auto it = ep.infos.find(key);
    if (it == ep.infos.end() || it->second.dim != dim || it->second.rows != n + 1) return nullptr;
    return &it->second;
  };
  const data::InfoColumn* qpos = find("qpos", spec.nq);
  const data::InfoColumn* qvel = find("qvel", spec.nv);
  if (!qpos || !qvel) {
    return bad("no infos/qpos (" + std::to_string(n + 1) + " x " + std::to_string(spec.nq) + ") and infos/qvel (" +
               std::to_string(n + 1) + " x " + std::to_string(spec.nv) +
               "); replay needs the recorded state (datasets from mimic collect have it)");
  }
  const data::InfoColumn* goal = info.goal_offset >= 0 ? find("goal", 2) : nullptr;
  if (info.goal_offset >= 0 && !goal) return bad("no infos/goal (" + std::to_string(n + 1) + " x 2)");
  if (static_cast<std::int64_t>(ep.actions.size()) != n * spec.act_dim) {
    return bad("actions have " + std::to_string(ep.actions.size()) + " values, expected " + std::to_string(n) +
               " x act_dim " + std::to_string(spec.act_dim));
  }
  const bool compare_obs = dataset.final_observation && dataset.meta.obs_dim == spec.obs_dim &&
                           static_cast<std::int64_t>(ep.observations.size()) == (n + 1) * spec.obs_dim;

  envs::EnvData d = env.make_data(1);
  env.reset(d, ep.seed ? static_cast<std::uint64_t>(*ep.seed) : 0);  // clears the episode bookkeeping
  std::vector<double> aux;
  if (goal) {
    aux = d.aux;
    const auto g = row(goal->values, 0, 2);
    aux[static_cast<std::size_t>(info.goal_offset)] = g[0];
    aux[static_cast<std::size_t>(info.goal_offset) + 1] = g[1];
  }
  env.set_state(d, 0, row(qpos->values, 0, spec.nq), row(qvel->values, 0, spec.nv), aux);
  ReplayReport report;
  report.steps = n;
  auto dev = [](std::span<const double> a, std::span<const double> b) {
    double m = 0;
    for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
    return std::isnan(m) ? INFINITY : m;
  };
  for (std::int64_t t = 0; t < n; ++t) {
    env.step(d, row(ep.actions, t, spec.act_dim));
    const double s = std::max(dev(std::span<const double>(d.qpos).first(static_cast<std::size_t>(spec.nq)),
                                  row(qpos->values, t + 1, spec.nq)),
                              dev(std::span<const double>(d.qvel).first(static_cast<std::size_t>(spec.nv)),
                                  row(qvel->values, t + 1, spec.nv)));
    if (s > 0 && report.first_deviating_step < 0) report.first_deviating_step = t;
    report.max_state_deviation = std::max(report.max_state_deviation, s);
    if (compare_obs)
      report.max_obs_deviation =
          std::max(report.max_obs_deviation, dev(env.obs(d, 0), row(ep.observations, t + 1, spec.obs_dim)));
    report.max_reward_deviation =
        std::max(report.max_reward_deviation, std::abs(d.reward[0] - ep.rewards[static_cast<std::size_t>(t)]));
  }
  return report;
}

}  // namespace mimic::learners::cli
