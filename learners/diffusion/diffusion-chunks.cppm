module;
#include <cstdint>
#include <span>
#include <vector>
export module mimic.learners.diffusion:chunks;
import mimic.core;

// Chunk datasets (docs/algorithms.md §6.5): every training window materialised once as an observation
// stack (T_o x obs_dim) and an action window (T_p x act_dim), normalised, float32.
export namespace mimic::learners::diffusion {

/// One demonstration episode: `length` actions and at least `length` observation rows (a final
/// observation row, if present, is never used by either windowing rule).
struct Demo {
  int length = 0;
  std::vector<float> obs;      // (≥ length x obs_dim)
  std::vector<float> actions;  // (length x act_dim)
};

/// Materialised training windows.
struct ChunkData {
  std::int64_t n = 0;
  int obs_dim = 0, act_dim = 0, obs_horizon = 0, pred_horizon = 0;
  std::vector<float> obs;      // (n x obs_horizon x obs_dim)
  std::vector<float> actions;  // (n x pred_horizon x act_dim)
};

/// How windows are cut and padded.
enum class Windowing {
  course,     ///< 579 create_sample_indices/sample_sequence: idx = −(T_o−1) … L − T_p + T_a − 1, edge repetition
  maniskill,  ///< MS-DP SmallDemoDataset: s = −(T_o−1) … L − T_o − 1, obs[0]/actions[0] prepended, pad action after
};

/// Cuts every episode into windows (L − 1 per episode under both rules with the reference
/// horizons). `pad_action` (act_dim) fills MS-DP windows past the episode end (ManiSkill's
/// [0, …, 0, gripper] rule; mimic's envs have no gripper, so zeros by default when empty).
ChunkData make_windows(std::span<const Demo> demos, Windowing rule, int obs_dim, int act_dim, int obs_horizon,
                       int pred_horizon, int action_horizon, std::span<const float> pad_action = {});

/// Number of windows make_windows produces for an episode of length L.
std::int64_t window_count(int length, Windowing rule, int obs_horizon, int pred_horizon, int action_horizon);

}  // namespace mimic::learners::diffusion
