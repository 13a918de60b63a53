module;
#include <cstdint>
#include <cstdio>
#include <functional>
#include <vector>
export module mimic.learners.bc;
import mimic.core;
import mimic.policies;
import mimic.learners.common;

export namespace mimic::learners::bc {

/// Behaviour-cloning settings (docs/algorithms.md §2, §3; the config keys of the same names).
struct BcOptions {
  int num_epochs = 500;        // passes over the shuffled data (579/571 style)
  std::int64_t num_iters = 0;  // > 0: this many minibatches instead of epochs (ManiSkill style)
  int batch_size = 32;         // full batches only; the partial one is dropped
  double lr = 1e-4;            // Adam, constant
  int log_every = 1;           // loss line every N epochs (iterations in iteration mode); 0 = none
  double log_divisor = 0.0;    // 0: running loss / batches (579); 10 reproduces 571's running_loss/10.
  int start_epoch = 0;         // --resume: epochs (iteration mode: log blocks) already done
};

/// Called after every epoch (or every log_every iterations) with the epoch index, the optimiser steps
/// so far and the epoch's mean batch loss; an error stops training and is returned as is.
using EpochHook = std::function<core::Expected<void>(int epoch, std::int64_t step, double mean_loss)>;

/// Per-epoch mean losses and the number of optimiser steps.
struct BcResult {
  std::vector<double> epoch_losses;  // (epochs) mean batch loss
  std::int64_t steps = 0;
};

/// Trains `policy` on `data` by minibatch maximum likelihood (Gaussian, autoregressive) or MSE
/// (deterministic MLP). Prints the handout's loss line `[%d] loss: %.8f` (or `Iteration {i}, loss: …`
/// in iteration mode) to `out` (may be null). `data_rng` draws every permutation. With `trainer`
/// (built on `policy` with Adam(lr), state possibly restored by --resume) it is used instead of a fresh one.
core::Expected<BcResult> train_bc(policies::Policy& policy, const Transitions& data, const BcOptions& options,
                                  core::Rng& data_rng, std::FILE* out, const EpochHook& hook = {},
                                  Trainer* trainer = nullptr);

}  // namespace mimic::learners::bc
