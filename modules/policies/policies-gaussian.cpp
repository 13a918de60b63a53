module;
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <vector>
module mimic.policies;
import mimic.core;
import mimic.nn;
import mimic.dist;

namespace mimic::policies {

GaussianPolicy::GaussianPolicy(const PolicySpec& spec) : Policy(spec) {
  trunk_ = nn::add_mlp(params_, "trunk", {spec.obs_dim, spec.hidden_dim, 2 * spec.act_dim, spec.hidden_depth});
}

void GaussianPolicy::init(core::Rng& rng) { nn::init_mlp(params_, trunk_, rng); }

nn::MlpWorkspace& GaussianPolicy::workspace(int n) {
  if (!ws_ || ws_->max_batch < n) ws_ = std::make_unique<nn::MlpWorkspace>(trunk_, n);
  return *ws_;
}

void GaussianPolicy::act(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
                         std::span<core::Rng> rngs) {
  if (n == 0) return;
  const int a = spec_.act_dim;
  const auto x = prepare_obs(obs, n);
  out_.resize(static_cast<std::size_t>(n) * 2 * a);
  nn::mlp_infer(trunk_, params_, x, out_, n, workspace(n));
  net_actions_.resize(static_cast<std::size_t>(n) * a);
  const auto view = dist::split_mean_log_std(out_, n, a);
  if (mode == ActMode::deterministic) {
    dist::gaussian_mode(net_actions_, view);
  } else {
    core::check(rngs.size() == static_cast<std::size_t>(n), "GaussianPolicy::act: sampling needs one Rng per row");
    // Row by row with the row's own stream, so the draw does not depend on the batch composition.
    for (int i = 0; i < n; ++i) {
      dist::GaussianView row{view.mean + static_cast<std::ptrdiff_t>(i) * view.ld,
                             view.log_std + static_cast<std::ptrdiff_t>(i) * view.ld, 1, a, view.ld};
      dist::gaussian_sample(std::span<float>(net_actions_).subspan(static_cast<std::size_t>(i) * a, a), row,
                            spec_.gaussian, rngs[i]);
    }
  }
  emit_actions(net_actions_, n, actions);
}

void GaussianPolicy::log_prob(std::span<const float> obs, std::span<const float> actions, int n, std::span<float> out) {
  if (n == 0) return;
  const int a = spec_.act_dim;
  const auto x = prepare_obs(obs, n);
  const auto target = prepare_actions(actions, n);
  out_.resize(static_cast<std::size_t>(n) * 2 * a);
  nn::mlp_infer(trunk_, params_, x, out_, n, workspace(n));
  dist::gaussian_log_prob(out.first(n), dist::split_mean_log_std(out_, n, a), target, spec_.gaussian);
}

double GaussianPolicy::loss_backward(std::span<const float> obs, std::span<const float> actions, int n,
                                     std::span<const float> weights) {
  core::check(n > 0, "GaussianPolicy::loss_backward: empty batch");
  const int a = spec_.act_dim;
  const auto x = prepare_obs(obs, n);
  const auto target = prepare_actions(actions, n);
  auto& ws = workspace(n);
  const auto fwd = nn::mlp_forward(trunk_, params_, x, n, ws);
  if (!fwd.finite) return std::numeric_limits<double>::quiet_NaN();
  dout_.resize(static_cast<std::size_t>(n) * 2 * a);
  double loss = 0.0;
  if (weights.empty()) {
    loss = dist::gaussian_nll_forward_backward(dout_, fwd.output, target, n, a, spec_.gaussian);
  } else {
    // Policy gradient: loss = −(1/n) Σ_b w_b Σ_d log N(a | μ, σ). With s = logσ after the clamp and
    // σ = e^s + eps: ∂/∂μ = −(w/n)(a − μ)/σ², ∂/∂s = −(w/n)((a − μ)²/σ³ − 1/σ)·e^s, zero outside the clamp.
    core::check(weights.size() == static_cast<std::size_t>(n), "GaussianPolicy::loss_backward: weights must be (n)");
    const auto& g = spec_.gaussian;
    const double half_log_2pi = 0.5 * std::log(2.0 * M_PI);
    const float inv_n = 1.0f / static_cast<float>(n);
    for (int b = 0; b < n; ++b) {
      const float* row = fwd.output.data() + static_cast<std::size_t>(b) * 2 * a;
      float* drow = dout_.data() + static_cast<std::size_t>(b) * 2 * a;
      const float w = weights[b];
      double lp = 0.0;
      for (int d = 0; d < a; ++d) {
        const float mu = row[d];
        const float raw = row[a + d];
        const bool inside = !g.clamp_log_std || (raw >= g.log_std_min && raw <= g.log_std_max);
        const float s = g.clamp_log_std ? std::fmin(std::fmax(raw, g.log_std_min), g.log_std_max) : raw;
        const float es = std::exp(s);
        const float sigma = es + g.std_eps;
        const float diff = target[static_cast<std::size_t>(b) * a + d] - mu;
        lp += -static_cast<double>(diff) * diff / (2.0 * sigma * sigma) - std::log(static_cast<double>(sigma)) -
              half_log_2pi;
        drow[d] = -w * inv_n * diff / (sigma * sigma);
        drow[a + d] = inside ? -w * inv_n * (diff * diff / (sigma * sigma * sigma) - 1.0f / sigma) * es : 0.0f;
      }
      loss -= w * lp;
    }
    loss /= n;
  }
  if (!std::isfinite(loss)) return std::numeric_limits<double>::quiet_NaN();
  nn::mlp_backward(trunk_, params_, x, dout_, n, ws);
  return loss;
}

}  // namespace mimic::policies
