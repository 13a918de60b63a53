module;
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>
module mimic.optim;

import mimic.core;
import mimic.nn;

namespace mimic::optim {

namespace {
typedef float V16 __attribute__((ext_vector_type(16)));
inline V16 load16(const float* p) {
  V16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store16(float* p, V16 v) { std::memcpy(p, &v, sizeof v); }
}  // namespace

OptimizerConfig adam(double lr, double weight_decay) {
  OptimizerConfig c;
  c.kind = OptimizerKind::adam;
  c.lr = lr;
  c.weight_decay = weight_decay;
  return c;
}

OptimizerConfig adamw(double lr, double weight_decay) {
  OptimizerConfig c = adam(lr, weight_decay);
  c.kind = OptimizerKind::adamw;
  return c;
}

OptimizerConfig sgd(double lr, double momentum, double weight_decay) {
  OptimizerConfig c;
  c.kind = OptimizerKind::sgd;
  c.lr = lr;
  c.momentum = momentum;
  c.weight_decay = weight_decay;
  return c;
}

Optimizer::Optimizer(std::size_t n, const OptimizerConfig& config) : config_(config), n_(n) {
  core::check(config.beta1 >= 0 && config.beta1 < 1 && config.beta2 >= 0 && config.beta2 < 1,
              "Optimizer: betas must lie in [0, 1)");
  core::check(config.eps >= 0 && config.weight_decay >= 0 && config.momentum >= 0,
              "Optimizer: negative hyper-parameter");
  core::check(!config.nesterov || (config.momentum > 0 && config.dampening == 0),
              "Optimizer: Nesterov momentum requires a momentum and zero dampening");
  if (config.kind == OptimizerKind::sgd) {
    if (config.momentum != 0) m_.assign(n, 0.0f);
  } else {
    m_.assign(n, 0.0f);
    v_.assign(n, 0.0f);
  }
}

Optimizer::Optimizer(const nn::ParamSet& params, const OptimizerConfig& config)
    : Optimizer(params.slab_size(), config) {}

void Optimizer::set_step_count(std::int64_t t) {
  core::check(t >= 0, "Optimizer::set_step_count: negative step count");
  step_ = t;
}

void Optimizer::reset() {
  step_ = 0;
  for (float& x : m_) x = 0;
  for (float& x : v_) x = 0;
}

std::vector<StateView> Optimizer::state() {
  std::vector<StateView> s;
  if (config_.kind == OptimizerKind::sgd) {
    if (!m_.empty()) s.push_back({"momentum_buffer", m_});
  } else {
    s.push_back({"exp_avg", m_});
    s.push_back({"exp_avg_sq", v_});
  }
  return s;
}

void Optimizer::step(std::span<float> params, std::span<const float> grads, double lr) {
  if (!(params.size() == n_ && grads.size() == n_)) [[unlikely]]
    core::fail("Optimizer::step: params (" + std::to_string(params.size()) + ") and grads (" +
               std::to_string(grads.size()) + ") must both have the optimiser's size " + std::to_string(n_));
  ++step_;
  float* __restrict p = params.data();
  const float* __restrict g = grads.data();
  const std::size_t n = n_;
  const float flr = static_cast<float>(lr);
  const float wd = static_cast<float>(config_.weight_decay);

  if (config_.kind == OptimizerKind::sgd) {
    // torch.optim.SGD: d = g + wd·p; buf = d on the first step, else momentum·buf + (1 − dampening)·d;
    // d = nesterov ? d + momentum·buf : buf; p −= lr·d.
    const float mom = static_cast<float>(config_.momentum);
    if (config_.momentum == 0.0) {
      for (std::size_t i = 0; i < n; ++i) p[i] -= flr * (g[i] + wd * p[i]);
      return;
    }
    float* __restrict b = m_.data();
    const float damp = static_cast<float>(1.0 - config_.dampening);
    const bool first = step_ == 1;
    const bool nesterov = config_.nesterov;
    for (std::size_t i = 0; i < n; ++i) {
      const float d = g[i] + wd * p[i];
      b[i] = first ? d : mom * b[i] + damp * d;
      const float u = nesterov ? d + mom * b[i] : b[i];
      p[i] -= flr * u;
    }
    return;
  }

  // torch.optim.Adam / AdamW (1.13 single-tensor path): bias corrections and the step size are
  // Python floats (double), rounded to float32 when applied, in this order:
  //   m = β1·m + (1−β1)·g;  v = β2·v + (1−β2)·g·g;  denom = sqrt(v)/sqrt(bc2) + ε;  p −= (lr/bc1)·m/denom.
  // (exact formulas; only the rounding of single operations may differ from PyTorch by an ulp)
  const double t = static_cast<double>(step_);
  const double bc1 = 1.0 - std::pow(config_.beta1, t);
  const double bc2 = 1.0 - std::pow(config_.beta2, t);
  const float step_size = static_cast<float>(lr / bc1);
  // PyTorch divides sqrt(v) by sqrt(bc2); multiplying by the reciprocal differs by at most an ulp
  // and saves one of the two vector divisions, which bound this loop.
  const float inv_bc2_sqrt = static_cast<float>(1.0 / std::sqrt(bc2));
  const float b1 = static_cast<float>(config_.beta1), b2 = static_cast<float>(config_.beta2);
  const float omb1 = static_cast<float>(1.0 - config_.beta1), omb2 = static_cast<float>(1.0 - config_.beta2);
  const float eps = static_cast<float>(config_.eps);
  float* __restrict m = m_.data();
  float* __restrict v = v_.data();
  if (config_.kind == OptimizerKind::adamw && config_.weight_decay != 0.0) {
    // Decoupled decay first: p.mul_(1 − lr·wd).
    const float decay = static_cast<float>(1.0 - lr * config_.weight_decay);
    for (std::size_t i = 0; i < n; ++i) p[i] *= decay;
  }
  const float l2 = config_.kind == OptimizerKind::adam ? wd : 0.0f;
  // Explicit 16-lane vectors: std::sqrt keeps errno semantics and would block vectorisation, and
  // this loop is the optimiser's whole cost. Lanes and the scalar tail compute identical values
  // (IEEE sqrt and division are correctly rounded).
  std::size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    V16 gi = load16(g + i), pi = load16(p + i), mi = load16(m + i), vi = load16(v + i);
    if (l2 != 0.0f) gi = gi + l2 * pi;
    mi = b1 * mi + omb1 * gi;
    vi = b2 * vi + omb2 * gi * gi;
    pi = pi - step_size * (mi / (__builtin_elementwise_sqrt(vi) * inv_bc2_sqrt + eps));
    store16(m + i, mi);
    store16(v + i, vi);
    store16(p + i, pi);
  }
  for (; i < n; ++i) {
    float gi = g[i];
    if (l2 != 0.0f) gi = gi + l2 * p[i];
    m[i] = b1 * m[i] + omb1 * gi;
    v[i] = b2 * v[i] + omb2 * gi * gi;
    p[i] = p[i] - step_size * (m[i] / (__builtin_elementwise_sqrt(v[i]) * inv_bc2_sqrt + eps));
  }
}

void Optimizer::step(nn::ParamSet& params, double lr) { step(params.values(), params.grads(), lr); }

float clip_grad_norm(std::span<float> grads, float max_norm) {
  core::check(max_norm > 0, "clip_grad_norm: max_norm must be positive");
  double sq = 0.0;
  for (float g : grads) sq += static_cast<double>(g) * g;
  const float norm = static_cast<float>(std::sqrt(sq));
  const float coef = static_cast<float>(static_cast<double>(max_norm) / (static_cast<double>(norm) + 1e-6));
  if (coef < 1.0f)
    for (float& g : grads) g *= coef;
  return norm;
}

float clip_grad_norm(nn::ParamSet& params, float max_norm) { return clip_grad_norm(params.grads(), max_norm); }

}  // namespace mimic::optim
