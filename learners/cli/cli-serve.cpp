module;
#include <cmath>
#include <cstdint>
#include <istream>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
module mimic.learners.cli;
import mimic.core;
import mimic.envs.api;

namespace mimic::learners::cli {
namespace {

using nlohmann::json;

std::string error_reply(std::string_view message) {
  return JsonLine().field_bool("ok", false).field_string("error", message).str();
}

// Reads `key` as an array of exactly `size` numbers into `out`; returns the problem, or "".
std::string read_numbers(const json& request, const char* key, std::size_t size, std::vector<double>& out) {
  const auto it = request.find(key);
  if (it == request.end()) return std::string("missing \"") + key + "\"";
  if (!it->is_array()) return std::string("\"") + key + "\" must be an array of numbers";
  if (it->size() != size) {
    return std::string("\"") + key + "\" has " + std::to_string(it->size()) + " numbers, expected " +
           std::to_string(size);
  }
  out.resize(size);
  for (std::size_t k = 0; k < size; ++k) {
    const json& v = (*it)[k];
    if (!v.is_number()) return std::string("\"") + key + "\"[" + std::to_string(k) + "] is not a number";
    out[k] = v.get<double>();
  }
  return "";
}

constexpr std::string_view kCommands = "spec, reset, step, get_state, set_state, expert, policy, close";

}  // namespace

ServeSession::ServeSession(ServeTarget target) : target_(std::move(target)) {
  core::check(target_.env != nullptr, "ServeSession: an env is required");
  data_ = target_.env->make_data(1);
  action_.assign(static_cast<std::size_t>(target_.env->spec().act_dim), 0.0);
  if (target_.expert) target_.expert->prepare(1, target_.expert_seed);
  if (target_.policy) target_.policy->prepare(1, target_.expert_seed);
}

std::string ServeSession::handle(std::string_view line) {
  const json request = json::parse(line.begin(), line.end(), nullptr, /*allow_exceptions=*/false);
  if (request.is_discarded()) return error_reply("malformed JSON");
  if (!request.is_object()) return error_reply("a request must be a JSON object");
  const auto cmd_it = request.find("cmd");
  if (cmd_it == request.end() || !cmd_it->is_string()) return error_reply("missing \"cmd\" string");
  const std::string cmd = cmd_it->get<std::string>();
  const envs::Env& env = *target_.env;
  const envs::EnvSpec& spec = env.spec();
  const auto nq = static_cast<std::size_t>(spec.nq);
  const auto nv = static_cast<std::size_t>(spec.nv);

  if (cmd == "spec") {
    JsonLine reply;
    reply.field_bool("ok", true)
        .field_string("env", spec.name)
        .field_int("obs_dim", spec.obs_dim)
        .field_int("act_dim", spec.act_dim)
        .field_array("act_low", spec.act_low)
        .field_array("act_high", spec.act_high)
        .field_int("max_steps", spec.max_steps)
        .field_int("nq", spec.nq)
        .field_int("nv", spec.nv)
        .field_number("dt", spec.dt)
        .field_bool("has_goal", target_.goal_offset >= 0)
        .field_bool("has_expert", target_.expert != nullptr)
        .field_bool("has_policy", target_.policy != nullptr);
    if (target_.policy) reply.field_string("policy", target_.policy_name);
    return reply.str();
  }
  if (cmd == "reset") {
    const auto seed_it = request.find("seed");
    if (seed_it != request.end() && !seed_it->is_null()) {
      const bool negative =
          seed_it->is_number_integer() && !seed_it->is_number_unsigned() && seed_it->get<std::int64_t>() < 0;
      if (!seed_it->is_number_integer() || negative) return error_reply("\"seed\" must be a non-negative integer");
      const auto seed = seed_it->get<std::uint64_t>();
      env.reset(data_, seed);
      if (target_.expert) target_.expert->prepare(1, seed);
      if (target_.policy) target_.policy->prepare(1, seed);
    } else {
      // No seed: the next episode of the current stream (Gymnasium's reset() without a seed).
      env.reset_env(data_, 0);
    }
    started_ = true;
    if (target_.expert) target_.expert->begin_episode(0, env.obs(data_, 0));
    if (target_.policy) target_.policy->begin_episode(0, env.obs(data_, 0));
    return JsonLine().field_bool("ok", true).field_array("obs", env.obs(data_, 0)).str();
  }
  if (cmd == "step") {
    if (!started_) return error_reply("step before reset: send {\"cmd\":\"reset\"} first");
    if (const std::string problem = read_numbers(request, "action", action_.size(), action_); !problem.empty()) {
      return error_reply(problem);
    }
    env.step(data_, action_);
    JsonLine info;
    info.field_bool("success", data_.success[0] != 0)
        .field_number("distance", data_.distance[0])
        .field_bool("invalid_action", data_.invalid[0] != 0);
    const std::size_t n_terms = spec.reward_terms.size();
    for (std::size_t k = 0; k < n_terms; ++k) info.field_number(spec.reward_terms[k], data_.reward_terms[k]);
    return JsonLine()
        .field_bool("ok", true)
        .field_array("obs", env.obs(data_, 0))
        .field_number("reward", data_.reward[0])
        .field_bool("terminated", data_.terminated[0] != 0)
        .field_bool("truncated", data_.truncated[0] != 0)
        .field_raw("info", info.str())
        .str();
  }
  if (cmd == "get_state") {
    JsonLine reply;
    reply.field_bool("ok", true)
        .field_array("qpos", std::span<const double>(data_.qpos).first(nq))
        .field_array("qvel", std::span<const double>(data_.qvel).first(nv));
    if (target_.goal_offset >= 0) {
      reply.field_array("goal",
                        std::span<const double>(data_.aux).subspan(static_cast<std::size_t>(target_.goal_offset), 2));
    }
    return reply.str();
  }
  if (cmd == "set_state") {
    std::vector<double> qpos, qvel, goal;
    if (std::string p = read_numbers(request, "qpos", nq, qpos); !p.empty()) return error_reply(p);
    if (std::string p = read_numbers(request, "qvel", nv, qvel); !p.empty()) return error_reply(p);
    std::vector<double> aux;  // empty keeps the env's extra state
    if (request.contains("goal")) {
      if (target_.goal_offset < 0) return error_reply("env " + spec.name + " has no goal");
      if (std::string p = read_numbers(request, "goal", 2, goal); !p.empty()) return error_reply(p);
      aux = data_.aux;
      aux[static_cast<std::size_t>(target_.goal_offset)] = goal[0];
      aux[static_cast<std::size_t>(target_.goal_offset) + 1] = goal[1];
    }
    for (const double v : qpos) {
      if (!std::isfinite(v)) return error_reply("\"qpos\" must be finite");
    }
    for (const double v : qvel) {
      if (!std::isfinite(v)) return error_reply("\"qvel\" must be finite");
    }
    env.set_state(data_, 0, qpos, qvel, aux);
    started_ = true;
    // A waypoint expert plans from where it starts, so a moved state is a fresh start for it.
    if (target_.expert) target_.expert->begin_episode(0, env.obs(data_, 0));
    if (target_.policy) target_.policy->begin_episode(0, env.obs(data_, 0));  // a moved state is a new history
    return JsonLine().field_bool("ok", true).field_array("obs", env.obs(data_, 0)).str();
  }
  if (cmd == "expert") {
    if (!target_.expert) return error_reply(target_.no_expert_reason);
    if (!started_) return error_reply("expert before reset: send {\"cmd\":\"reset\"} first");
    target_.expert->act(0, env.obs(data_, 0), action_);
    return JsonLine().field_bool("ok", true).field_array("action", action_).str();
  }
  if (cmd == "policy") {
    if (!target_.policy) return error_reply("no policy: start mimic serve with --checkpoint C");
    if (!started_) return error_reply("policy before reset: send {\"cmd\":\"reset\"} first");
    target_.policy->act(0, env.obs(data_, 0), action_);
    return JsonLine().field_bool("ok", true).field_array("action", action_).str();
  }
  if (cmd == "close") {
    closed_ = true;
    return JsonLine().field_bool("ok", true).str();
  }
  return error_reply("unknown cmd '" + cmd + "'; valid: " + std::string(kCommands));
}

int serve_lines(ServeSession& session, std::istream& in, std::ostream& out) {
  std::string line;
  while (!session.closed() && std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();  // tolerate CRLF clients
    out << session.handle(line) << '\n';
    out.flush();
  }
  return 0;
}

}  // namespace mimic::learners::cli
