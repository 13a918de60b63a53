module;
#include <cstdint>
#include <source_location>
#include <span>
#include <vector>
// Internal partition (not exported, so nothing here reaches importers of mimic.envs.reacher):
// the action noise both Reacher experts (analytic, course MLP) add, unclipped, after their
// controller, kept in one place so the two experts draw the same streams the same way.
module mimic.envs.reacher:noise;

import mimic.core;

namespace mimic::envs::reacher {

// Env i draws from Rng(seed).split(i), one normal per action component.
class ActionNoise {
 public:
  // One stream per env; called from Expert::prepare.
  void prepare(int n_envs, std::uint64_t seed);
  // action[k] += sigma * N(0, 1) for k = 0, 1, ... from env i's stream; sigma 0 draws nothing.
  // `who` names the expert in the misuse message (act before prepare), which points at the caller.
  void add(int i, double sigma, std::span<double> action, const char* who,
           std::source_location where = std::source_location::current());

 private:
  std::vector<core::Rng> streams_;  // (n_envs)
};

}  // namespace mimic::envs::reacher
