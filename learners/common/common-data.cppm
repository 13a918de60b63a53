module;
#include <cstdint>
#include <span>
#include <vector>
export module mimic.learners.common:data;

export namespace mimic::learners {

/// One rollout, as the course's path dicts hold it (docs/data_formats.md §1.1), plus what evaluation needs.
struct Path {
  int length = 0;               // T steps taken
  std::vector<double> obs;      // (T x obs_dim) o_t, the observation each action was taken in
  std::vector<double> actions;  // (T x act_dim) executed actions
  std::vector<double> labels;   // (T x act_dim) expert labels of obs (DAgger, demonstrations); empty without an expert
  std::vector<double> rewards;  // (T)
  bool terminated = false;      // the last step ended the episode (goal reached, pendulum fell)
  bool success = false;         // the env's success flag at the final state
  double total_reward = 0.0;    // Σ rewards
};

/// Training pairs stacked over paths: what BC and DAgger train on (float32, like the references'
/// torch tensors). The observation row stays unnormalised; policies apply their own statistics.
struct Transitions {
  int obs_dim = 0;
  int act_dim = 0;
  std::vector<float> obs;      // (size x obs_dim)
  std::vector<float> actions;  // (size x act_dim)

  /// Number of (observation, action) pairs.
  [[nodiscard]] int size() const { return obs_dim == 0 ? 0 : static_cast<int>(obs.size() / obs_dim); }
  /// Appends (o_t, label_t) of every step of `path` (its labels, or its actions when it has none).
  void append(const Path& path);
  /// Appends raw rows: obs (n x obs_dim) and actions (n x act_dim).
  void append_rows(std::span<const double> obs_rows, std::span<const double> action_rows);
};

/// Transitions of a set of paths, labels preferred.
Transitions stack_paths(std::span<const Path> paths, int obs_dim, int act_dim);

}  // namespace mimic::learners
