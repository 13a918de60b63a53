module;
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
module mimic.learners.bc;
import mimic.core;
import mimic.optim;
import mimic.policies;
import mimic.learners.common;

namespace mimic::learners::bc {

core::Expected<BcResult> train_bc(policies::Policy& policy, const Transitions& data, const BcOptions& o,
                                  core::Rng& data_rng, std::FILE* out, const EpochHook& hook, Trainer* external) {
  if (data.size() < o.batch_size) {
    return core::make_error(core::ErrorCode::invalid_argument, "bc: the dataset has " + std::to_string(data.size()) +
                                                                   " samples, fewer than batch_size " +
                                                                   std::to_string(o.batch_size));
  }
  std::optional<Trainer> own;
  if (!external) own.emplace(policy, optim::adam(o.lr));
  Trainer& trainer = external ? *external : *own;
  BcResult result;
  if (o.num_iters > 0) {
    const std::int64_t chunk = std::max(1, o.log_every);
    int block = o.start_epoch;
    for (std::int64_t done = std::min<std::int64_t>(o.num_iters, block * chunk); done < o.num_iters; ++block) {
      const std::int64_t count = std::min(chunk, o.num_iters - done);
      auto loss = trainer.iterations(data, o.batch_size, count, data_rng);
      if (!loss) return loss.error();
      done += count;
      const double mean = loss->sum / loss->batches;
      result.epoch_losses.push_back(mean);
      if (out && o.log_every > 0)
        std::fprintf(out, "Iteration %lld, loss: %s\n", static_cast<long long>(done - 1), python_repr(mean).c_str());
      if (hook) {
        if (auto ok = hook(block, trainer.steps(), mean); !ok) return ok.error();
      }
    }
    result.steps = trainer.steps();
    return result;
  }
  for (int epoch = o.start_epoch; epoch < o.num_epochs; ++epoch) {
    auto loss = trainer.epoch(data, o.batch_size, data_rng);
    if (!loss) return loss.error().with_context("bc epoch " + std::to_string(epoch));
    const double mean = loss->sum / loss->batches;
    result.epoch_losses.push_back(mean);
    if (out && o.log_every > 0 && epoch % o.log_every == 0) {
      const double shown = o.log_divisor > 0 ? loss->sum / o.log_divisor : mean;
      std::fprintf(out, "[%d] loss: %s\n", epoch, fixed(shown, 8).c_str());
    }
    if (hook) {
      if (auto ok = hook(epoch, trainer.steps(), mean); !ok) return ok.error();
    }
  }
  result.steps = trainer.steps();
  return result;
}

}  // namespace mimic::learners::bc
