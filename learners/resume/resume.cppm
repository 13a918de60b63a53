module;
#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>
export module mimic.learners.resume;
import mimic.core;
import mimic.checkpoint;
import mimic.optim;
import mimic.policies;
import mimic.learners.common;

export namespace mimic::learners::resume {

/// The run's bookkeeping at a snapshot: where the loop continues and what the run folder holds so far.
struct Progress {
  int next = 0;                      // epochs / DAgger rounds / REINFORCE iterations completed
  double best = -1.0;                // best periodic success rate so far (best.ckpt)
  bool saved_best = false;           // best.ckpt was written by a periodic evaluation
  int last_good_epoch = -1;          // the NaN stop's last finite epoch
  std::string metrics_csv;           // metrics.csv as it stood
  std::vector<std::string> command;  // the command line after `mimic` ("train", "--env", ...), for --resume DIR alone
};

/// The live objects of a training loop that a snapshot captures and restores. Null members are
/// absent for that algorithm (baseline* only for REINFORCE, data only for DAgger).
struct Loop {
  policies::Policy* policy = nullptr;
  Trainer* trainer = nullptr;            // the policy's optimiser and sampler state
  core::Rng* order = nullptr;            // the data-order stream
  policies::Policy* baseline = nullptr;  // REINFORCE's value baseline
  Trainer* baseline_trainer = nullptr;
  Transitions* data = nullptr;  // DAgger's aggregated data
};

/// A snapshot read back: the raw checkpoint (tensors, RNG states) and the bookkeeping.
struct Snapshot {
  checkpoint::Checkpoint ckpt;
  Progress progress;
};

/// The snapshot's file name inside a run folder.
inline constexpr const char* kFileName = "resume.ckpt";
/// The snapshot of run folder `dir`: dir/resume.ckpt.
std::string path_in(const std::string& dir);

/// Writes the snapshot to `path` atomically (temp + fsync + rename): a SIGKILL at any moment
/// leaves either the previous snapshot or this one. Whole parameter slabs are stored, so a
/// restore is bitwise.
core::Expected<void> save(const std::string& path, const Loop& loop, const Progress& progress);

/// Reads a snapshot; a missing or corrupt file is one error naming the path and the cause.
core::Expected<Snapshot> load(const std::string& path);

/// Copies the snapshot into `loop`: weights, optimiser moments and t, step counts, sampler
/// permutation, the data-order RNG and DAgger's data. A snapshot of another architecture or
/// algorithm is ErrorCode::mismatch naming the first entry that does not fit.
core::Expected<void> restore(const Snapshot& snapshot, const Loop& loop);

// The envelope every snapshot shares, for loops with their own payload (mimic.learners.diffusion):
// they fill a Checkpoint with these building blocks and seal it with write_snapshot, and load()
// reads it like any other (its "resume.next", "resume.command" and "order").

/// A double as text that reads back bitwise ("%.17g").
std::string exact_text(double v);

/// One network's training state under "<net>.": the whole parameter slab ("<net>.values"), the
/// optimiser's moments ("<net>.opt.<state>") and step count, the step count of its loop, and the
/// minibatch permutation with its cursor.
void put_net(checkpoint::Checkpoint& c, const std::string& net, std::span<const float> values, optim::Optimizer& opt,
             std::int64_t steps, std::span<const std::int64_t> permutation, std::int64_t position);

/// What get_net hands back for the loop to restore itself (its step count, permutation, cursor).
struct NetProgress {
  std::int64_t steps = 0;
  std::vector<std::int64_t> permutation;  // (n) the current epoch's order
  std::int64_t position = 0;              // next position in it
};
/// Reads put_net's entries: copies the slab into `values` and the moments and step count into
/// `opt`. A missing entry or one of another size is ErrorCode::mismatch naming it.
core::Expected<NetProgress> get_net(const checkpoint::Checkpoint& c, const std::string& net, std::span<float> values,
                                    optim::Optimizer& opt);

/// Copies the float32 entry `name` of `list` into `out`; missing or of another size: ErrorCode::mismatch.
core::Expected<void> read_f32(std::span<const checkpoint::NamedTensor> list, const std::string& name,
                              std::span<float> out);
/// The optimizer counter `name`; missing: ErrorCode::mismatch.
core::Expected<std::int64_t> read_counter(const checkpoint::Checkpoint& c, const std::string& name);
/// The metadata entry `name` written with exact_text; missing: ErrorCode::mismatch.
core::Expected<double> read_exact(const checkpoint::Checkpoint& c, const std::string& name);

/// Seals `c` as a snapshot — "resume.next" = next, "resume.command" (the arguments joined by
/// '\n'), the data-order RNG state "order" — and writes it to `path` atomically (temp + fsync +
/// rename), so a SIGKILL at any moment leaves either the previous snapshot or this one.
core::Expected<void> write_snapshot(const std::string& path, checkpoint::Checkpoint& c, std::int64_t next,
                                    const std::vector<std::string>& command, const core::Rng& order);

/// When a loop writes its snapshot: after every `every` units (epochs, rounds, iterations), or
/// with every == 0 once `seconds` of wall time have passed since the last one. Skipped after the
/// last unit, where the run's final checkpoints take over.
class Schedule {
 public:
  /// A schedule; every > 0 counts units, every == 0 uses wall time.
  Schedule(int every, double seconds);
  /// True when the snapshot after unit `next` (1-based count of completed units) of `total` is due.
  bool due(int next, int total);

 private:
  int every_;
  double seconds_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace mimic::learners::resume
