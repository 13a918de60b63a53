module;
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>
module mimic.policies;
import mimic.core;
import mimic.nn;
import mimic.dist;

namespace mimic::policies {

AutoregressivePolicy::AutoregressivePolicy(const PolicySpec& spec) : Policy(spec) {
  core::check(static_cast<int>(spec.low.size()) == spec.act_dim && static_cast<int>(spec.high.size()) == spec.act_dim,
              "AutoregressivePolicy: the spec needs bounds (fit_bounds)");
  for (int j = 0; j < spec.act_dim; ++j) {
    trunks_.push_back(nn::add_mlp(params_, "trunks." + std::to_string(j),
                                  {spec.obs_dim + j, spec.hidden_dim, spec.bins, spec.hidden_depth}));
    // (high − low)/B in float32, as the reference's tensors compute it.
    width_.push_back((spec.high[j] - spec.low[j]) / static_cast<float>(spec.bins));
  }
  ws_.resize(spec.act_dim);
}

void AutoregressivePolicy::init(core::Rng& rng) {
  for (const auto& t : trunks_) nn::init_mlp(params_, t, rng);
}

nn::MlpWorkspace& AutoregressivePolicy::workspace(int j, int n) {
  auto& ws = ws_[j];
  if (!ws || ws->max_batch < n) ws = std::make_unique<nn::MlpWorkspace>(trunks_[j], n);
  return *ws;
}

int AutoregressivePolicy::discretize(float a, int j) const {
  const float k = std::floor((a - spec_.low[j]) / (width_[j] + 1e-8f));
  if (!(k >= 0.0f)) return 0;  // also maps NaN to bucket 0 rather than an out-of-range index
  return static_cast<int>(std::min(k, static_cast<float>(spec_.bins - 1)));
}

float AutoregressivePolicy::undiscretize(int k, int j) const {
  return static_cast<float>(k) * width_[j] + spec_.low[j] + 0.5f * width_[j];
}

std::span<const float> AutoregressivePolicy::build_input(std::span<const float> obs, std::span<const float> cond, int n,
                                                         int j) {
  const int d = spec_.obs_dim;
  const int a = spec_.act_dim;
  const int w = d + j;
  x_.resize(static_cast<std::size_t>(n) * w);
  for (int b = 0; b < n; ++b) {
    float* row = x_.data() + static_cast<std::size_t>(b) * w;
    std::copy_n(obs.data() + static_cast<std::size_t>(b) * d, d, row);
    std::copy_n(cond.data() + static_cast<std::size_t>(b) * a, j, row + d);
  }
  return std::span<const float>(x_.data(), static_cast<std::size_t>(n) * w);
}

std::span<const float> AutoregressivePolicy::teacher_values(std::span<const float> actions, int n) {
  const int a = spec_.act_dim;
  cond_.resize(static_cast<std::size_t>(n) * a);
  for (int b = 0; b < n; ++b) {
    for (int j = 0; j < a; ++j) {
      const float v = actions[static_cast<std::size_t>(b) * a + j];
      cond_[static_cast<std::size_t>(b) * a + j] =
          spec_.condition == ArCondition::raw ? v : undiscretize(discretize(v, j), j);
    }
  }
  return cond_;
}

void AutoregressivePolicy::act(std::span<const double> obs, int n, std::span<double> actions, ActMode mode,
                               std::span<core::Rng> rngs) {
  if (n == 0) return;
  const int a = spec_.act_dim;
  const int bins = spec_.bins;
  core::check(mode == ActMode::deterministic || rngs.size() == static_cast<std::size_t>(n),
              "AutoregressivePolicy::act: sampling needs one Rng per row");
  const auto x = prepare_obs(obs, n);
  // prepare_obs wrote obs_scratch_; keep a view that build_input (which writes x_) does not touch.
  values_.assign(static_cast<std::size_t>(n) * a, 0.0f);
  logits_.resize(static_cast<std::size_t>(n) * bins);
  labels_.resize(n);
  for (int j = 0; j < a; ++j) {
    const auto xj = build_input(x, values_, n, j);
    nn::mlp_infer(trunks_[j], params_, xj, logits_, n, workspace(j, n));
    if (mode == ActMode::deterministic) {
      dist::categorical_mode(labels_, logits_, n, bins);
    } else {
      for (int b = 0; b < n; ++b) {
        dist::categorical_sample(std::span<int>(labels_).subspan(b, 1),
                                 std::span<const float>(logits_).subspan(static_cast<std::size_t>(b) * bins, bins), 1,
                                 bins, rngs[b]);
      }
    }
    for (int b = 0; b < n; ++b) values_[static_cast<std::size_t>(b) * a + j] = undiscretize(labels_[b], j);
  }
  for (int b = 0; b < n; ++b) {
    for (int j = 0; j < a; ++j) {
      actions[static_cast<std::size_t>(b) * a + j] = values_[static_cast<std::size_t>(b) * a + j];
    }
  }
}

void AutoregressivePolicy::logits(std::span<const float> obs, std::span<const float> actions, int n, int j,
                                  std::span<float> out) {
  const auto x = prepare_obs(obs, n);
  const auto cond = teacher_values(actions, n);
  const auto xj = build_input(x, cond, n, j);
  nn::mlp_infer(trunks_[j], params_, xj, out.first(static_cast<std::size_t>(n) * spec_.bins), n, workspace(j, n));
}

void AutoregressivePolicy::log_prob(std::span<const float> obs, std::span<const float> actions, int n,
                                    std::span<float> out) {
  if (n == 0) return;
  const int a = spec_.act_dim;
  const int bins = spec_.bins;
  const auto x = prepare_obs(obs, n);
  const auto cond = teacher_values(actions, n);
  logits_.resize(static_cast<std::size_t>(n) * bins);
  labels_.resize(n);
  std::vector<float> lp(n);
  std::fill_n(out.begin(), n, 0.0f);
  for (int j = 0; j < a; ++j) {
    const auto xj = build_input(x, cond, n, j);
    nn::mlp_infer(trunks_[j], params_, xj, logits_, n, workspace(j, n));
    for (int b = 0; b < n; ++b) labels_[b] = discretize(actions[static_cast<std::size_t>(b) * a + j], j);
    dist::categorical_log_prob(lp, logits_, labels_, n, bins);
    for (int b = 0; b < n; ++b) out[b] += lp[b];
  }
}

double AutoregressivePolicy::loss_backward(std::span<const float> obs, std::span<const float> actions, int n,
                                           std::span<const float> weights) {
  core::check(n > 0, "AutoregressivePolicy::loss_backward: empty batch");
  core::check(weights.empty() || weights.size() == static_cast<std::size_t>(n),
              "AutoregressivePolicy::loss_backward: weights must be (n)");
  const int a = spec_.act_dim;
  const int bins = spec_.bins;
  const auto x = prepare_obs(obs, n);
  const auto cond = teacher_values(actions, n);
  dlogits_.resize(static_cast<std::size_t>(n) * bins);
  labels_.resize(n);
  double loss = 0.0;
  for (int j = 0; j < a; ++j) {
    const auto xj = build_input(x, cond, n, j);
    auto& ws = workspace(j, n);
    const auto fwd = nn::mlp_forward(trunks_[j], params_, xj, n, ws);
    if (!fwd.finite) return std::numeric_limits<double>::quiet_NaN();
    for (int b = 0; b < n; ++b) labels_[b] = discretize(actions[static_cast<std::size_t>(b) * a + j], j);
    if (weights.empty()) {
      // −mean_b Σ_j log p_j = Σ_j (−mean_b log p_j): each dimension's cross-entropy adds up.
      loss += dist::categorical_nll_forward_backward(dlogits_, fwd.output, labels_, n, bins);
    } else {
      // −(1/n) Σ_b w_b log p_j(c_b): gradient (w_b/n)(softmax − onehot).
      std::vector<float> logp(static_cast<std::size_t>(n) * bins);
      dist::categorical_log_softmax(logp, fwd.output, n, bins);
      double lj = 0.0;
      for (int b = 0; b < n; ++b) {
        const float w = weights[b] / static_cast<float>(n);
        for (int c = 0; c < bins; ++c) {
          const std::size_t i = static_cast<std::size_t>(b) * bins + c;
          dlogits_[i] = w * (std::exp(logp[i]) - (c == labels_[b] ? 1.0f : 0.0f));
        }
        lj -= static_cast<double>(weights[b]) * logp[static_cast<std::size_t>(b) * bins + labels_[b]];
      }
      loss += lj / n;
    }
    nn::mlp_backward(trunks_[j], params_, xj, dlogits_, n, ws);
  }
  return std::isfinite(loss) ? loss : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace mimic::policies
