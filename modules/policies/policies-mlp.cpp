module;
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <vector>
module mimic.policies;
import mimic.core;
import mimic.nn;

namespace mimic::policies {

MlpPolicy::MlpPolicy(const PolicySpec& spec) : Policy(spec) {
  trunk_ = nn::add_mlp(params_, "trunk", {spec.obs_dim, spec.hidden_dim, spec.act_dim, spec.hidden_depth});
}

void MlpPolicy::init(core::Rng& rng) { nn::init_mlp(params_, trunk_, rng); }

nn::MlpWorkspace& MlpPolicy::workspace(int n) {
  // Grows only when a batch is larger than any seen so far (setup, not the steady-state loop).
  if (!ws_ || ws_->max_batch < n) ws_ = std::make_unique<nn::MlpWorkspace>(trunk_, n);
  return *ws_;
}

void MlpPolicy::act(std::span<const double> obs, int n, std::span<double> actions, ActMode, std::span<core::Rng>) {
  if (n == 0) return;
  const auto x = prepare_obs(obs, n);
  out_.resize(static_cast<std::size_t>(n) * spec_.act_dim);
  nn::mlp_infer(trunk_, params_, x, out_, n, workspace(n));
  emit_actions(out_, n, actions);
}

void MlpPolicy::log_prob(std::span<const float>, std::span<const float>, int, std::span<float>) {
  core::fail("MlpPolicy::log_prob: the deterministic MLP has no density");
}

double MlpPolicy::loss_backward(std::span<const float> obs, std::span<const float> actions, int n,
                                std::span<const float> weights) {
  core::check(weights.empty(), "MlpPolicy::loss_backward: the MSE policy takes no per-sample weights");
  core::check(n > 0, "MlpPolicy::loss_backward: empty batch");
  const int a = spec_.act_dim;
  const auto x = prepare_obs(obs, n);
  const auto target = prepare_actions(actions, n);
  auto& ws = workspace(n);
  const auto fwd = nn::mlp_forward(trunk_, params_, x, n, ws);
  if (!fwd.finite) return std::numeric_limits<double>::quiet_NaN();
  dout_.resize(static_cast<std::size_t>(n) * a);
  double loss = nn::mse_forward_backward(dout_.data(), fwd.output.data(), target.data(), n * a);
  if (spec_.mse_reduction == MseReduction::sum_dims_mean_batch) {
    // (1/n) Σ_i ‖â_i − a_i‖² is act_dim times F.mse_loss (HW-BC's written formula).
    loss *= a;
    for (float& g : dout_) g *= static_cast<float>(a);
  }
  nn::mlp_backward(trunk_, params_, x, dout_, n, ws);
  return loss;
}

}  // namespace mimic::policies
