module;
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>
export module mimic.learners.cli:serve;
import mimic.core;
import mimic.envs.api;

export namespace mimic::learners::cli {

/// What `mimic serve` drives: one env (n_envs = 1, no auto-reset) and optionally its expert.
struct ServeTarget {
  std::unique_ptr<envs::Env> env;        // the same implementation the batched API runs
  std::unique_ptr<envs::Expert> expert;  // may be null: "expert" then replies no_expert_reason
  std::string no_expert_reason;          // why there is no expert (shown in the error reply)
  int goal_offset = -1;                  // index of the goal [x, y] in EnvData::aux, -1 without a goal
  std::uint64_t expert_seed = 0;         // seeds the expert until the first seeded reset
  // --checkpoint: a trained policy (any kind, diffusion too) behind the "policy" command, driven
  // through the Expert interface (prepare on seeded resets, begin_episode on every reset and
  // set_state, so a stateful policy starts each episode afresh). May be null.
  std::unique_ptr<envs::Expert> policy;
  std::string policy_name;  // shown in "spec" ("" without a policy)
};

/// The JSON-lines step protocol (README "mimic serve"): one request object per line, exactly
/// one reply object per request. Errors never end the session; they become {"ok":false,...}.
/// "policy" replies the loaded policy's action for the current observation (like "expert").
class ServeSession {
 public:
  /// Takes ownership of the env and expert.
  explicit ServeSession(ServeTarget target);
  /// Handles one request line and returns the reply line (no newline).
  std::string handle(std::string_view request);
  /// True after a "close" request.
  [[nodiscard]] bool closed() const { return closed_; }

 private:
  ServeTarget target_;
  envs::EnvData data_;
  std::vector<double> action_;  // (act_dim) scratch
  bool started_ = false;        // a reset or set_state has happened
  bool closed_ = false;
};

/// Reads request lines from `in` until "close" or end of input, writing each reply line to
/// `out` and flushing it before the next request is read. Returns the process exit status (0).
int serve_lines(ServeSession& session, std::istream& in, std::ostream& out);

}  // namespace mimic::learners::cli
