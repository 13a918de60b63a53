module;
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>
module mimic.data;

import mimic.core;

namespace mimic::data {

std::int64_t Episode::n_steps() const { return static_cast<std::int64_t>(rewards.size()); }

namespace {

core::Error bad(std::size_t e, const std::string& what) {
  return core::make_error(core::ErrorCode::mismatch, "episode " + std::to_string(e) + ": " + what);
}

std::string count(std::size_t got, std::int64_t rows, std::int64_t dim) {
  return "has " + std::to_string(got) + " values, expected " + std::to_string(rows) + " x " + std::to_string(dim);
}

}  // namespace

core::Expected<void> validate(const Dataset& d) {
  const auto& m = d.meta;
  if (m.obs_dim <= 0 || m.act_dim <= 0)
    return core::make_error(core::ErrorCode::mismatch, "obs_dim " + std::to_string(m.obs_dim) + " and act_dim " +
                                                           std::to_string(m.act_dim) + " must be positive");
  if ((!m.action_low.empty() && static_cast<std::int64_t>(m.action_low.size()) != m.act_dim) ||
      (!m.action_high.empty() && static_cast<std::int64_t>(m.action_high.size()) != m.act_dim))
    return core::make_error(core::ErrorCode::mismatch, "action bounds do not have act_dim entries");
  if (!m.obs_keys.empty()) {
    std::int64_t sum = 0;
    for (const auto& k : m.obs_keys) sum += k.dim;
    if (sum != m.obs_dim)
      return core::make_error(core::ErrorCode::mismatch, "observation keys cover " + std::to_string(sum) +
                                                             " columns, obs_dim is " + std::to_string(m.obs_dim));
  }
  for (std::size_t e = 0; e < d.episodes.size(); ++e) {
    const Episode& ep = d.episodes[e];
    const std::int64_t n = ep.n_steps();
    const std::int64_t obs_rows = d.final_observation ? n + 1 : n;
    if (static_cast<std::int64_t>(ep.observations.size()) != obs_rows * m.obs_dim)
      return bad(e, "observations " + count(ep.observations.size(), obs_rows, m.obs_dim));
    if (static_cast<std::int64_t>(ep.actions.size()) != n * m.act_dim)
      return bad(e, "actions " + count(ep.actions.size(), n, m.act_dim));
    if (static_cast<std::int64_t>(ep.terminations.size()) != n)
      return bad(e,
                 "terminations has " + std::to_string(ep.terminations.size()) + " rows, rewards " + std::to_string(n));
    if (static_cast<std::int64_t>(ep.truncations.size()) != n)
      return bad(e, "truncations has " + std::to_string(ep.truncations.size()) + " rows, rewards " + std::to_string(n));
    if (!ep.success.empty() && static_cast<std::int64_t>(ep.success.size()) != n + 1 &&
        static_cast<std::int64_t>(ep.success.size()) != n)
      return bad(e, "infos/success has " + std::to_string(ep.success.size()) + " rows, expected " +
                        std::to_string(n + 1) + " or " + std::to_string(n));
    for (const auto& [name, col] : ep.infos) {
      if (col.dim <= 0 || (col.flat && col.dim != 1) ||
          static_cast<std::int64_t>(col.values.size()) != col.rows * col.dim)
        return bad(e, "infos/" + name + " " + count(col.values.size(), col.rows, col.dim));
    }
  }
  return {};
}

std::int64_t total_steps(const Dataset& d) {
  std::int64_t n = 0;
  for (const auto& ep : d.episodes) n += ep.n_steps();
  return n;
}

std::vector<std::int64_t> episode_ends(const Dataset& d) {
  std::vector<std::int64_t> ends;
  std::int64_t n = 0;
  for (const auto& ep : d.episodes) ends.push_back(n += ep.n_steps());
  return ends;
}

Pairs training_pairs(const Dataset& d) {
  core::check(static_cast<bool>(validate(d)), "training_pairs: the dataset does not validate");
  Pairs p;
  p.obs_dim = d.meta.obs_dim;
  p.act_dim = d.meta.act_dim;
  p.n = total_steps(d);
  p.obs.reserve(static_cast<std::size_t>(p.n * p.obs_dim));
  p.actions.reserve(static_cast<std::size_t>(p.n * p.act_dim));
  for (const auto& ep : d.episodes) {
    // obs[:-1]: the final observation has no action; per-step datasets have no final row.
    const std::size_t obs_values = static_cast<std::size_t>(ep.n_steps() * p.obs_dim);
    for (std::size_t i = 0; i < obs_values; ++i) p.obs.push_back(static_cast<float>(ep.observations[i]));
    for (double a : ep.actions) p.actions.push_back(static_cast<float>(a));
  }
  p.episode_ends = episode_ends(d);
  return p;
}

core::Expected<void> check_dims(const Dataset& d, std::string_view path, std::int64_t env_obs_dim,
                                std::int64_t env_act_dim) {
  const std::string where = "dataset " + std::string(path) + ": ";
  if (d.meta.obs_dim != env_obs_dim)
    return core::make_error(core::ErrorCode::mismatch, where + "obs_dim " + std::to_string(d.meta.obs_dim) +
                                                           " != env obs_dim " + std::to_string(env_obs_dim));
  if (d.meta.act_dim != env_act_dim)
    return core::make_error(core::ErrorCode::mismatch, where + "act_dim " + std::to_string(d.meta.act_dim) +
                                                           " != env act_dim " + std::to_string(env_act_dim));
  return {};
}

}  // namespace mimic::data
