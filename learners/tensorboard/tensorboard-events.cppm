module;
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>
export module mimic.learners.tensorboard:events;
import mimic.core;

export namespace mimic::learners::tensorboard {

/// One scalar point: TensorBoard's (tag, step, value) and the wall-clock second it was logged.
struct ScalarEvent {
  std::string tag;  // e.g. "train/loss", "eval/success_rate"
  std::int64_t step = 0;
  double value = 0.0;  // stored as float32 (Summary.Value.simple_value), as SummaryWriter.add_scalar does
  double wall_time = 0.0;
};

/// Writes one TensorBoard event file, as PyTorch's SummaryWriter does: the file-version event,
/// then one Event (Summary with a simple_value) per scalar, TFRecord-framed (length, masked
/// CRC32C of the length, the Event proto, masked CRC32C of it). Records are buffered and reach
/// the file at flush(); a record is never half-written by a flush.
class EventWriter {
 public:
  /// Creates dir/events.out.tfevents.<seconds>.<host>.<pid>.<k> (k keeps names unique within a
  /// process). `restart_step` >= 0 also writes a SessionLog START at that step: a resumed run,
  /// so TensorBoard drops the earlier file's points from that step on.
  static core::Expected<EventWriter> open(const std::string& dir, std::int64_t restart_step = -1);
  EventWriter(EventWriter&& other) noexcept;
  EventWriter& operator=(EventWriter&& other) noexcept;
  EventWriter(const EventWriter&) = delete;
  EventWriter& operator=(const EventWriter&) = delete;
  /// Flushes and closes the file.
  ~EventWriter();

  /// Queues scalar `tag` = `value` at `step`, stamped with the current wall-clock time.
  void scalar(std::string_view tag, std::int64_t step, double value);
  /// Appends the queued records to the file and flushes it; errors name the file.
  core::Expected<void> flush();
  /// The event file's path.
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  EventWriter() = default;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string pending_;  // framed records not yet written
};

/// What an event file holds, read back with every length and CRC checked.
struct EventFile {
  std::string file_version;            // "brain.Event:2"
  std::vector<ScalarEvent> scalars;    // in file order
  std::vector<std::int64_t> restarts;  // steps of SessionLog START events
};

/// Reads a TensorBoard event file (what EventWriter writes); a bad frame or CRC is ErrorCode::corrupt naming the
/// record.
core::Expected<EventFile> read_event_file(const std::string& path);

}  // namespace mimic::learners::tensorboard
