module;
#include <cstdint>
#include <span>
#include <utility>
#include <vector>
export module mimic.learners.common:trainer;
import mimic.core;
import mimic.optim;
import mimic.policies;
import :data;

export namespace mimic::learners {

/// Loss summed over the full batches of one epoch.
struct EpochLoss {
  double sum = 0.0;  // Σ batch losses (the references' running_loss)
  int batches = 0;   // N // batch_size
};

/// Minibatch maximum-likelihood / MSE training of one policy with one Adam (the course loops keep a
/// single optimiser for the whole run, DAgger included). Scratch buffers are sized on the first
/// batch; later steps do not allocate.
class Trainer {
 public:
  /// Trains `policy` with the given optimiser settings (constant lr).
  Trainer(policies::Policy& policy, const optim::OptimizerConfig& config);

  /// One epoch as the 579 loops run it (docs/algorithms.md §1.6): a fresh permutation of 0..N−1 from `rng`,
  /// then N // batch_size full batches in that order; the remainder is dropped. A non-finite loss
  /// stops with ErrorCode::numeric before the optimiser step (the weights stay those of the last good step).
  core::Expected<EpochLoss> epoch(const Transitions& data, int batch_size, core::Rng& rng);

  /// `count` minibatches drawn without replacement from a permutation that is re-drawn whenever it
  /// runs out (the ManiSkill RandomSampler + BatchSampler(drop_last) loop).
  core::Expected<EpochLoss> iterations(const Transitions& data, int batch_size, std::int64_t count, core::Rng& rng);

  /// zero_grad → loss_backward → Adam step on explicit rows; weights as in Policy::loss_backward.
  core::Expected<double> step(std::span<const float> obs, std::span<const float> actions, int n,
                              std::span<const float> weights = {});

  /// Optimiser steps taken so far.
  [[nodiscard]] std::int64_t steps() const { return steps_; }
  /// The optimiser (its state is part of a resumable checkpoint).
  [[nodiscard]] optim::Optimizer& optimizer() { return optimizer_; }
  /// The iteration-mode sampler's current permutation (empty between epochs in epoch mode) and
  /// how much of it is used: with steps() and the optimiser, what `--resume` saves.
  [[nodiscard]] const std::vector<std::int64_t>& permutation() const { return perm_; }
  /// Rows of permutation() already drawn.
  [[nodiscard]] std::int64_t permutation_position() const { return perm_pos_; }
  /// Restores steps() and the sampler position from a resumable checkpoint (the optimiser's own
  /// state is restored through optimizer()).
  void restore(std::int64_t steps, std::vector<std::int64_t> permutation, std::int64_t position) {
    steps_ = steps;
    perm_ = std::move(permutation);
    perm_pos_ = position;
  }

 private:
  core::Expected<double> batch_step(const Transitions& data, std::span<const std::int64_t> rows);
  policies::Policy& policy_;
  optim::Optimizer optimizer_;
  std::int64_t steps_ = 0;
  std::vector<std::int64_t> perm_;
  std::int64_t perm_pos_ = 0;
  std::vector<float> obs_;  // (batch x obs_dim)
  std::vector<float> act_;  // (batch x act_dim)
};

}  // namespace mimic::learners
