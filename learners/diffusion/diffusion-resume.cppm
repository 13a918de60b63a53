module;
#include <cstdint>
#include <optional>
#include <string>
#include <vector>
export module mimic.learners.diffusion:resume;
import mimic.core;
import mimic.checkpoint;
import mimic.policies;
import mimic.learners.resume;
import :trainer;
import :records;

// `--resume runs/NAME` for diffusion runs: runs/NAME/resume.ckpt holds the whole training state
// (weights, AdamW moments and t, EMA shadow and count, the batch RNG, the epoch permutation and
// its cursor, the loop's running sums and best periodic success), written atomically, so a run
// killed at any moment continues bitwise as if it had never stopped.
export namespace mimic::learners::diffusion {

/// The training loop's bookkeeping that lives outside the Trainer (run()'s locals).
struct LoopState {
  std::int64_t next = 0;     // steps completed
  double epoch_sum = 0;      // loss sum of the current epoch / log interval
  std::int64_t epoch_n = 0;  // steps in it
  double best = -1;          // best periodic success rate (best.ckpt)
  double final_loss = 0;     // the last step's loss
};

/// Snapshots of one run folder, and their restore.
class Resume {
 public:
  /// Snapshots go to dir/resume.ckpt after every `every` steps (0 = once 10 s have passed);
  /// `command` (the arguments after `mimic`, without --resume) is recorded for --resume DIR alone.
  Resume(std::string dir, int every, std::vector<std::string> command);
  /// Reads dir/resume.ckpt and checks it was written by the same command: a missing, corrupt or
  /// foreign snapshot is an error naming the folder. Call before anything is written.
  core::Expected<void> load();
  /// Copies a loaded snapshot into the live objects (a no-op without load()); call once before
  /// the first step. A snapshot of another architecture or recipe is ErrorCode::mismatch.
  core::Expected<void> start(Trainer& trainer, policies::DiffusionPolicy& policy, LoopState& state);
  /// After every step (state.next = steps done of `total`): writes the snapshot when due.
  core::Expected<void> after_step(Trainer& trainer, const policies::DiffusionPolicy& policy, const LoopState& state,
                                  std::int64_t total);
  /// The run finished: removes the snapshot (a later --resume then says the run has finished).
  void finish();
  /// The run's metrics.csv state joins every snapshot and is restored by start() (null = none).
  void attach(Records* records) { records_ = records; }
  /// True when start() continued from a snapshot.
  [[nodiscard]] bool resumed() const { return resumed_; }

 private:
  std::string dir_;
  resume::Schedule schedule_;
  std::vector<std::string> command_;
  std::optional<checkpoint::Checkpoint> loaded_;
  bool resumed_ = false;
  Records* records_ = nullptr;
};

}  // namespace mimic::learners::diffusion
