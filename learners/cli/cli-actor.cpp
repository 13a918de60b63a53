module;
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>
module mimic.learners.cli;
import mimic.core;
import mimic.checkpoint;
import mimic.envs.api;
import mimic.policies;

namespace mimic::learners::cli {

PolicyActor::PolicyActor(std::unique_ptr<policies::Policy> policy, policies::ActMode mode)
    : policy_(std::move(policy)), mode_(mode) {}

void PolicyActor::prepare(int, std::uint64_t seed) {
  rng_ = {core::Rng(core::mix64(seed, 0x706f6c696379ull))};
}  // "policy"

void PolicyActor::begin_episode(int, std::span<const double>) {
  const int row = 0;
  policy_->begin_episodes(1, std::span<const int>(&row, 1));
}

void PolicyActor::act(int, std::span<const double> obs, std::span<double> action) {
  policy_->act(obs, 1, action, mode_, rng_);
}

const policies::PolicySpec& PolicyActor::spec() const { return policy_->spec(); }

std::string checkpoint_meta(const checkpoint::Checkpoint& c, const std::string& key) {
  const auto it = c.metadata.find(key);
  return it == c.metadata.end() ? std::string() : it->second;
}

}  // namespace mimic::learners::cli
