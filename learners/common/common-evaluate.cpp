module;
#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>
module mimic.learners.common;
import mimic.core;
import mimic.envs.api;
import mimic.policies;

namespace mimic::learners {

EvalResult evaluate(const envs::Env& env, policies::Policy& policy, const EvalProtocol& p) {
  RolloutOptions o;
  o.episodes = p.episodes;
  o.episode_length = p.episode_length;
  o.env_seed = p.env_seed;
  o.policy_seed = p.policy_seed;
  o.mode = p.deterministic ? policies::ActMode::deterministic : policies::ActMode::sample;
  // The reference resets twice per episode (evaluate() and rollout()); mimic resets once (docs/algorithms.md §8.1).
  const auto paths = rollout(env, &policy, nullptr, o);
  std::vector<double> returns;
  std::vector<std::uint8_t> success;
  std::vector<int> lengths;
  for (const auto& path : paths) {
    returns.push_back(path.total_reward);
    lengths.push_back(path.length);
    const bool ok = p.rule == SuccessRule::survived ? path.length == p.episode_length : path.success;
    success.push_back(ok ? 1 : 0);
  }
  auto r = summarize(std::move(returns), std::move(success), std::move(lengths));
  if (p.route_label) {
    for (const auto& path : paths) r.routes.push_back(p.route_label(path.obs, env.spec().obs_dim));
  }
  return r;
}

std::vector<RouteCount> success_routes(const EvalResult& r) {
  std::vector<RouteCount> out;
  for (std::size_t k = 0; k < r.routes.size(); ++k) {
    if (!r.success[k]) continue;
    auto it = std::find_if(out.begin(), out.end(), [&](const RouteCount& c) { return c.route == r.routes[k]; });
    if (it == out.end()) {
      out.push_back({r.routes[k], 1});
    } else {
      ++it->successes;
    }
  }
  return out;
}

std::string routes_line(const EvalResult& r) {
  if (r.routes.empty()) return {};
  std::string out = "routes of successful episodes:";
  const auto counts = success_routes(r);
  if (counts.empty()) out += " none";
  for (std::size_t i = 0; i < counts.size(); ++i) {
    out += (i ? ", " : " ") + counts[i].route + " " + std::to_string(counts[i].successes);
  }
  return out + "\n";
}

EvalResult summarize(std::vector<double> returns, std::vector<std::uint8_t> success, std::vector<int> lengths) {
  EvalResult r;
  r.episodes = static_cast<int>(returns.size());
  core::check(r.episodes > 0 && success.size() == returns.size(), "summarize: need matching, non-empty outcomes");
  double sum_all = 0.0, sum_success = 0.0;
  for (int k = 0; k < r.episodes; ++k) {
    sum_all += returns[k];
    if (success[k]) {
      ++r.successes;
      sum_success += returns[k];
    }
  }
  r.success_rate = static_cast<double>(r.successes) / r.episodes;
  r.avg_reward_success = sum_success / (r.successes > 0 ? r.successes : 1);
  r.avg_reward_all = sum_all / r.episodes;
  r.wilson = wilson_interval(r.successes, r.episodes);
  r.returns = std::move(returns);
  r.success = std::move(success);
  r.lengths = std::move(lengths);
  return r;
}

std::string episode_lines(const EvalResult& r) {
  std::string out;
  for (int k = 0; k < r.episodes; ++k) {
    out += "test " + std::to_string(k) + ", success " + python_bool(r.success[k] != 0) + ", reward " +
           python_repr(r.returns[k]) + "\n";
  }
  return out;
}

std::string summary_lines(const EvalResult& r) {
  return "Success rate:  " + python_repr(r.success_rate) + "\n" +
         "Average reward (success only):  " + python_repr(r.avg_reward_success) + "\n" +
         "Average reward (all):  " + python_repr(r.avg_reward_all) + "\n";
}

std::string wilson_line(const EvalResult& r) {
  return "Success rate 95% Wilson interval:  [" + python_repr(r.wilson.low) + ", " + python_repr(r.wilson.high) + "]\n";
}

std::string eval_json(const EvalResult& r, std::uint64_t seed) {
  nlohmann::ordered_json j;
  j["success_rate"] = r.success_rate;
  j["wilson_low"] = r.wilson.low;
  j["wilson_high"] = r.wilson.high;
  j["avg_reward_success"] = r.avg_reward_success;
  j["avg_reward_all"] = r.avg_reward_all;
  j["episodes"] = r.episodes;
  j["seed"] = seed;
  if (!r.routes.empty()) {
    nlohmann::ordered_json routes = nlohmann::ordered_json::object();
    for (const auto& c : success_routes(r)) routes[c.route] = c.successes;
    j["success_routes"] = routes;
  }
  return j.dump(2) + "\n";
}

}  // namespace mimic::learners
