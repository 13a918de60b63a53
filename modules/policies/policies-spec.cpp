module;
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.policies;
import mimic.core;
import mimic.dist;

namespace mimic::policies {

using core::ErrorCode;
using core::make_error;

std::string_view kind_name(PolicyKind kind) {
  switch (kind) {
    case PolicyKind::mlp:
      return "mlp";
    case PolicyKind::gaussian:
      return "gaussian";
    case PolicyKind::autoregressive:
      return "autoregressive";
    case PolicyKind::diffusion:
      return "diffusion";
  }
  return "?";
}

core::Expected<PolicyKind> parse_kind(std::string_view name) {
  if (name == "mlp") return PolicyKind::mlp;
  if (name == "gaussian") return PolicyKind::gaussian;
  if (name == "autoregressive") return PolicyKind::autoregressive;
  return make_error(ErrorCode::invalid_argument,
                    "unknown policy '" + std::string(name) + "'; valid: mlp, gaussian, autoregressive");
}

Normalizer fit_normalizer(std::span<const float> rows, int dim) {
  core::check(dim > 0 && rows.size() % static_cast<std::size_t>(dim) == 0 && !rows.empty(),
              "fit_normalizer: rows must be a non-empty (n x dim) block");
  const std::size_t n = rows.size() / static_cast<std::size_t>(dim);
  std::vector<double> sum(dim, 0.0), sq(dim, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < dim; ++d) sum[d] += rows[i * dim + d];
  }
  Normalizer out;
  out.mean.resize(dim);
  out.std.resize(dim);
  for (int d = 0; d < dim; ++d) {
    const double m = sum[d] / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) sq[d] += (rows[i * dim + d] - m) * (rows[i * dim + d] - m);
    out.mean[d] = static_cast<float>(m);
    // Population std (ddof 0) guarded by 1e-8, as the HW-BC contract's solved copy does.
    out.std[d] = static_cast<float>(std::sqrt(sq[d] / static_cast<double>(n)) + 1e-8);
  }
  return out;
}

void fit_bounds(PolicySpec& spec, std::span<const float> actions, float margin) {
  const int a = spec.act_dim;
  core::check(a > 0 && !actions.empty() && actions.size() % a == 0, "fit_bounds: actions must be (n x act_dim)");
  spec.low.assign(a, std::numeric_limits<float>::infinity());
  spec.high.assign(a, -std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const int d = static_cast<int>(i % a);
    spec.low[d] = std::min(spec.low[d], actions[i]);
    spec.high[d] = std::max(spec.high[d], actions[i]);
  }
  // float32 arithmetic, like the reference's torch tensors.
  for (int d = 0; d < a; ++d) {
    spec.low[d] = spec.low[d] - margin;
    spec.high[d] = spec.high[d] + margin;
  }
}

core::Expected<void> validate(const PolicySpec& s) {
  auto bad = [](std::string what) { return make_error(ErrorCode::invalid_argument, "policy spec: " + what); };
  if (s.obs_dim <= 0) return bad("obs_dim must be positive");
  if (s.act_dim <= 0) return bad("act_dim must be positive");
  if (s.hidden_dim <= 0) return bad("hidden_dim must be positive");
  if (s.hidden_depth < 0) return bad("hidden_depth must be >= 0");
  if (s.kind == PolicyKind::autoregressive) {
    if (s.bins < 2) return bad("bins must be >= 2");
    if (static_cast<int>(s.low.size()) != s.act_dim || static_cast<int>(s.high.size()) != s.act_dim)
      return bad("autoregressive bounds need act_dim values");
    for (int d = 0; d < s.act_dim; ++d) {
      if (!(std::isfinite(s.low[d]) && std::isfinite(s.high[d]) && s.high[d] > s.low[d]))
        return bad("autoregressive bounds of dim " + std::to_string(d) + " must be finite with high > low");
    }
  }
  if (s.kind == PolicyKind::autoregressive && s.act_norm.active())
    return bad("the autoregressive policy takes no action normalisation (its buckets come from the data's range)");
  auto check_norm = [&](const Normalizer& n, int dim, const char* what) -> core::Expected<void> {
    if (!n.active()) return {};
    if (static_cast<int>(n.mean.size()) != dim || static_cast<int>(n.std.size()) != dim)
      return bad(std::string(what) + " normaliser has the wrong size");
    for (float v : n.std) {
      if (!(v > 0) || !std::isfinite(v)) return bad(std::string(what) + " normaliser std must be positive");
    }
    return {};
  };
  if (auto ok = check_norm(s.obs_norm, s.obs_dim, "obs"); !ok) return ok;
  if (auto ok = check_norm(s.act_norm, s.act_dim, "action"); !ok) return ok;
  return {};
}

std::string describe(const PolicySpec& s) {
  auto mlp = [&](std::string in, int out) {
    return "mlp(" + in + ", " + std::to_string(s.hidden_dim) + ", " + std::to_string(out) + ", " +
           std::to_string(s.hidden_depth) + ")";
  };
  std::string text;
  switch (s.kind) {
    case PolicyKind::mlp:
      text = "mlp " + mlp(std::to_string(s.obs_dim), s.act_dim);
      break;
    case PolicyKind::gaussian:
      text = "gaussian " + mlp(std::to_string(s.obs_dim), 2 * s.act_dim);
      break;
    case PolicyKind::autoregressive:
      text = "autoregressive " + std::to_string(s.act_dim) + " x " + mlp(std::to_string(s.obs_dim) + "+j", s.bins);
      break;
    case PolicyKind::diffusion:  // the architecture lives in the DiffusionSpec (describe(DiffusionSpec))
      text = "diffusion (obs_dim " + std::to_string(s.obs_dim) + ", act_dim " + std::to_string(s.act_dim) + ")";
      break;
  }
  if (s.obs_norm.active()) text += ", obs normalised";
  if (s.act_norm.active()) text += ", actions normalised";
  return text;
}

std::string spec_to_json(const PolicySpec& s) {
  nlohmann::ordered_json j;
  j["kind"] = std::string(kind_name(s.kind));
  j["obs_dim"] = s.obs_dim;
  j["act_dim"] = s.act_dim;
  j["hidden_dim"] = s.hidden_dim;
  j["hidden_depth"] = s.hidden_depth;
  if (s.kind == PolicyKind::gaussian) {
    j["clamp_log_std"] = s.gaussian.clamp_log_std;
    j["log_std_min"] = s.gaussian.log_std_min;
    j["log_std_max"] = s.gaussian.log_std_max;
    j["std_eps"] = s.gaussian.std_eps;
  }
  if (s.kind == PolicyKind::autoregressive) {
    j["bins"] = s.bins;
    j["low"] = s.low;
    j["high"] = s.high;
    j["condition"] = s.condition == ArCondition::centres ? "centres" : "raw";
  }
  if (s.kind == PolicyKind::mlp) {
    j["mse_reduction"] = s.mse_reduction == MseReduction::mean_all ? "mean_all" : "sum_dims_mean_batch";
  }
  j["obs_normalized"] = s.obs_norm.active();
  j["act_normalized"] = s.act_norm.active();
  return j.dump();
}

std::pair<bool, bool> normalization_flags(std::string_view text) {
  const auto j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return {false, false};
  auto flag = [&](const char* key) { return j.contains(key) && j[key].is_boolean() && j[key].get<bool>(); };
  return {flag("obs_normalized"), flag("act_normalized")};
}

core::Expected<PolicySpec> spec_from_json(std::string_view text) {
  const auto j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  auto bad = [](std::string what) { return make_error(ErrorCode::corrupt, "policy architecture: " + what); };
  if (j.is_discarded() || !j.is_object()) return bad("not a JSON object");
  PolicySpec s;
  auto get_int = [&](const char* key, int& out) -> bool {
    if (!j.contains(key) || !j[key].is_number_integer()) return false;
    out = j[key].get<int>();
    return true;
  };
  if (!j.contains("kind") || !j["kind"].is_string()) return bad("missing 'kind'");
  auto kind = parse_kind(j["kind"].get<std::string>());
  if (!kind) return bad(kind.error().message);
  s.kind = *kind;
  if (!get_int("obs_dim", s.obs_dim) || !get_int("act_dim", s.act_dim) || !get_int("hidden_dim", s.hidden_dim) ||
      !get_int("hidden_depth", s.hidden_depth))
    return bad("missing obs_dim, act_dim, hidden_dim or hidden_depth");
  if (s.kind == PolicyKind::gaussian) {
    if (!j.contains("clamp_log_std") || !j.contains("log_std_min") || !j.contains("log_std_max") ||
        !j.contains("std_eps"))
      return bad("missing gaussian fields");
    s.gaussian.clamp_log_std = j["clamp_log_std"].get<bool>();
    s.gaussian.log_std_min = j["log_std_min"].get<float>();
    s.gaussian.log_std_max = j["log_std_max"].get<float>();
    s.gaussian.std_eps = j["std_eps"].get<float>();
  }
  if (s.kind == PolicyKind::autoregressive) {
    if (!get_int("bins", s.bins) || !j.contains("low") || !j.contains("high") || !j.contains("condition"))
      return bad("missing autoregressive fields");
    s.low = j["low"].get<std::vector<float>>();
    s.high = j["high"].get<std::vector<float>>();
    s.condition = j["condition"].get<std::string>() == "raw" ? ArCondition::raw : ArCondition::centres;
  }
  if (s.kind == PolicyKind::mlp && j.contains("mse_reduction")) {
    s.mse_reduction = j["mse_reduction"].get<std::string>() == "mean_all" ? MseReduction::mean_all
                                                                          : MseReduction::sum_dims_mean_batch;
  }
  return s;
}

}  // namespace mimic::policies
