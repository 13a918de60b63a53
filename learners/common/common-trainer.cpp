module;
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>
module mimic.learners.common;
import mimic.core;
import mimic.optim;
import mimic.policies;

namespace mimic::learners {

Trainer::Trainer(policies::Policy& policy, const optim::OptimizerConfig& config)
    : policy_(policy), optimizer_(policy.params(), config) {}

core::Expected<double> Trainer::step(std::span<const float> obs, std::span<const float> actions, int n,
                                     std::span<const float> weights) {
  auto& params = policy_.params();
  params.zero_grad();
  const double loss = policy_.loss_backward(obs, actions, n, weights);
  if (!std::isfinite(loss)) {
    return core::make_error(core::ErrorCode::numeric,
                            "training loss is " + std::string(std::isnan(loss) ? "NaN" : "infinite") +
                                " at optimiser step " + std::to_string(steps_ + 1) + " (try a lower lr)");
  }
  optimizer_.step(params);
  ++steps_;
  return loss;
}

core::Expected<double> Trainer::batch_step(const Transitions& data, std::span<const std::int64_t> rows) {
  const int od = data.obs_dim;
  const int ad = data.act_dim;
  const int n = static_cast<int>(rows.size());
  obs_.resize(static_cast<std::size_t>(n) * od);
  act_.resize(static_cast<std::size_t>(n) * ad);
  for (int r = 0; r < n; ++r) {
    const std::size_t i = static_cast<std::size_t>(rows[r]);
    for (int d = 0; d < od; ++d) obs_[static_cast<std::size_t>(r) * od + d] = data.obs[i * od + d];
    for (int d = 0; d < ad; ++d) act_[static_cast<std::size_t>(r) * ad + d] = data.actions[i * ad + d];
  }
  return step(obs_, act_, n);
}

core::Expected<EpochLoss> Trainer::epoch(const Transitions& data, int batch_size, core::Rng& rng) {
  core::check(batch_size > 0, "Trainer::epoch: batch_size must be positive");
  const int n = data.size();
  perm_.resize(n);
  rng.permutation(perm_);
  EpochLoss out;
  for (int b = 0; b + batch_size <= n; b += batch_size) {
    auto loss = batch_step(data, std::span<const std::int64_t>(perm_).subspan(b, batch_size));
    if (!loss) return loss.error();
    out.sum += *loss;
    ++out.batches;
  }
  perm_pos_ = 0;
  perm_.clear();
  return out;
}

core::Expected<EpochLoss> Trainer::iterations(const Transitions& data, int batch_size, std::int64_t count,
                                              core::Rng& rng) {
  const int n = data.size();
  core::check(batch_size > 0 && batch_size <= n, "Trainer::iterations: need 0 < batch_size <= dataset size");
  EpochLoss out;
  for (std::int64_t it = 0; it < count; ++it) {
    if (perm_.empty() || perm_pos_ + batch_size > static_cast<std::int64_t>(perm_.size())) {
      perm_.resize(n);
      rng.permutation(perm_);
      perm_pos_ = 0;
    }
    auto loss = batch_step(data, std::span<const std::int64_t>(perm_).subspan(perm_pos_, batch_size));
    if (!loss) return loss.error();
    perm_pos_ += batch_size;
    out.sum += *loss;
    ++out.batches;
  }
  return out;
}

}  // namespace mimic::learners
