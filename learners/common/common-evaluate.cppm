module;
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>
export module mimic.learners.common:evaluate;
import mimic.core;
import mimic.envs.api;
import mimic.policies;
import :stats;

export namespace mimic::learners {

/// When an evaluation episode counts as a success (docs/algorithms.md §8.1, §8.2).
enum class SuccessRule {
  final_state,  ///< the env's success flag at the final state (Reacher: distance < 0.1; PointMaze: goal reached)
  survived,     ///< the episode ran the full episode_length steps (571 policy gradient: len(path) == 200)
};

/// An evaluation protocol: the course's 100 runs, each capped at episode_length, stochastic or
/// deterministic. Episode k resets from Rng(env_seed).split(k) and samples from Rng(policy_seed).split(k);
/// all episodes run as one batch, so a result is a deterministic function of the seeds and weights.
struct EvalProtocol {
  int episodes = 100;
  int episode_length = 50;
  bool deterministic = false;
  SuccessRule rule = SuccessRule::final_state;
  std::uint64_t env_seed = 0;
  std::uint64_t policy_seed = 0;
  // Optional: names each episode's route from its observations (T x obs_dim), e.g. the
  // pointmaze-course corridors (EnvInfo::route_label); empty = no route split.
  std::function<std::string(std::span<const double> observations, int obs_dim)> route_label = nullptr;
};

/// Per-episode outcomes and the course's summary numbers.
struct EvalResult {
  std::vector<double> returns;        // (episodes) Σ rewards
  std::vector<std::uint8_t> success;  // (episodes)
  std::vector<int> lengths;           // (episodes)
  int successes = 0;
  int episodes = 0;
  double success_rate = 0.0;        // successes / episodes
  double avg_reward_success = 0.0;  // Σ successful returns / max(successes, 1)
  double avg_reward_all = 0.0;      // Σ returns / episodes
  Interval wilson;                  // 95 % Wilson interval of the success rate
  std::vector<std::string> routes;  // (episodes) route names if the protocol had a route_label, else empty
};

/// A route's count among the successful episodes ("left", "right", …), in first-seen order.
struct RouteCount {
  std::string route;
  int successes = 0;
};

/// Runs the protocol on `env` with `policy`.
EvalResult evaluate(const envs::Env& env, policies::Policy& policy, const EvalProtocol& protocol);

/// Summary numbers from per-episode outcomes (the course's formulas, Python float arithmetic).
EvalResult summarize(std::vector<double> returns, std::vector<std::uint8_t> success, std::vector<int> lengths);

/// "test {k}, success {True|False}, reward {R}" per episode, one line each (docs/algorithms.md §8.4).
std::string episode_lines(const EvalResult& result);
/// The three course summary lines, with two spaces after each colon (docs/algorithms.md §8.4).
std::string summary_lines(const EvalResult& result);
/// The Wilson line `mimic eval` adds: "Success rate 95% Wilson interval:  [low, high]".
std::string wilson_line(const EvalResult& result);
/// The routes of the successful episodes with their counts (empty without routes).
std::vector<RouteCount> success_routes(const EvalResult& result);
/// "routes of successful episodes: left 40, right 45" (empty without routes).
std::string routes_line(const EvalResult& result);
/// eval.json: success_rate, wilson_low, wilson_high, avg_reward_success, avg_reward_all, episodes, seed,
/// and with routes "success_routes": {route: count over successful episodes}.
std::string eval_json(const EvalResult& result, std::uint64_t seed);

}  // namespace mimic::learners
