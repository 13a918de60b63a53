module;
#include <string>
#include <string_view>
export module mimic.learners.cli:files;
import mimic.core;

export namespace mimic::learners::cli {

/// An output file or directory that appears at its path only when commit() succeeds, so a failed
/// or killed command never leaves a half-written result. Writers fill temp_path() (a hidden
/// sibling, same filesystem), commit() renames it into place; destruction without commit removes it.
class AtomicOutput {
 public:
  /// Prepares a temporary sibling of `path` (a directory when `directory`), creating missing
  /// parent directories. A directory target must be absent or empty.
  static core::Expected<AtomicOutput> create(std::string path, bool directory);
  AtomicOutput(AtomicOutput&& other) noexcept;
  AtomicOutput& operator=(AtomicOutput&& other) noexcept;
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  ~AtomicOutput();

  /// Where the writer puts the content.
  [[nodiscard]] const std::string& temp_path() const { return temp_; }
  /// The final path, as the user gave it.
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Renames the temporary into place (replacing a file, or an empty directory).
  core::Expected<void> commit();

 private:
  AtomicOutput() = default;
  void discard();
  std::string path_;
  std::string temp_;
  bool directory_ = false;
  bool live_ = false;  // temp_ exists and is ours to remove
};

/// Writes `text` to `path` atomically (temp + rename).
core::Expected<void> write_text_atomic(const std::string& path, std::string_view text);

/// Reads a whole file; the error names the path as given and the cause.
core::Expected<std::string> read_text(const std::string& path);

}  // namespace mimic::learners::cli
