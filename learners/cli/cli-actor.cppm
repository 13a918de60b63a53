module;
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>
export module mimic.learners.cli:actor;
import mimic.core;
import mimic.checkpoint;
import mimic.envs.api;
import mimic.policies;

export namespace mimic::learners::cli {

/// A trained policy behind the Expert interface that `mimic render`'s loop and `mimic serve`'s
/// session drive: one env, the policy's own sampling stream, and a stateful policy (diffusion:
/// observation history, action chunk) starting every episode afresh.
class PolicyActor final : public envs::Expert {
 public:
  /// Acts with `policy` in `mode` (the mean / most likely action, or sampled).
  PolicyActor(std::unique_ptr<policies::Policy> policy, policies::ActMode mode);
  /// Seeds the sampling stream (mix64(seed, "policy")); one env only.
  void prepare(int n_envs, std::uint64_t seed) override;
  /// Starts the policy's episode state afresh.
  void begin_episode(int i, std::span<const double> obs) override;
  /// The policy's action at `obs`.
  void act(int i, std::span<const double> obs, std::span<double> action) override;
  /// The policy's architecture (obs_dim / act_dim checks against the env).
  [[nodiscard]] const policies::PolicySpec& spec() const;

 private:
  std::unique_ptr<policies::Policy> policy_;
  policies::ActMode mode_;
  std::vector<core::Rng> rng_ = {core::Rng(0)};  // (1) replaced by prepare()
};

/// A checkpoint's metadata value for `key` ("env", "episode_length", ...), "" when absent.
std::string checkpoint_meta(const checkpoint::Checkpoint& checkpoint, const std::string& key);

}  // namespace mimic::learners::cli
