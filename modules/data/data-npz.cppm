module;
#include <string>
export module mimic.data:npz;

import mimic.core;
import :dataset;

export namespace mimic::data {

/// Reads a NumPy .npz of demonstrations. Required arrays: `observations` and `actions`, float32
/// or float64, either
///  * per-episode 3-d: observations (E x T_o x obs_dim), actions (E x T x act_dim) (or E x T for
///    one action dimension), with T_o = T + 1 (final observations) or T_o = T (per-step, as the
///    course file stores them), or
///  * flat: observations (N x obs_dim), actions (N x act_dim), split by `episode_ends` (exclusive
///    cumulative ends), else by the last-step flags of `dones`, `terminals` or `terminations`,
///    else one episode.
/// Optional: `rewards` ((E x T), (E x T x 1), (N,) or (N, 1); zeros when absent),
/// `terminations`/`terminals` and `truncations`/`timeouts` flags, and `next_observations`
/// (same shape as per-step observations), which supplies the final observation of each episode.
/// Per-step data without next_observations keeps Dataset::final_observation = false: every
/// observation row has its action and training_pairs uses all rows. When no flags are given,
/// the last step of each episode is marked truncated (a time limit). Errors name the file and
/// the arrays' shapes.
core::Expected<Dataset> read_npz_dataset(const std::string& path);

}  // namespace mimic::data
