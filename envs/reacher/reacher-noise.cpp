module;
#include <cstdint>
#include <source_location>
#include <span>
#include <string>
#include <vector>
module mimic.envs.reacher;
import mimic.core;
import :noise;

namespace mimic::envs::reacher {

void ActionNoise::prepare(int n_envs, std::uint64_t seed) {
  const core::Rng root(seed);
  streams_.clear();
  for (int i = 0; i < n_envs; ++i) streams_.push_back(root.split(static_cast<std::uint64_t>(i)));
}

void ActionNoise::add(int i, double sigma, std::span<double> action, const char* who, std::source_location where) {
  if (!(sigma > 0.0)) return;
  // The message is built only on failure: act() runs every env step.
  if (!(i >= 0 && i < static_cast<int>(streams_.size()))) [[unlikely]]
    core::fail(std::string(who) + ": call prepare first", where);
  for (double& a : action) a += sigma * streams_[i].normal();
}

}  // namespace mimic::envs::reacher
