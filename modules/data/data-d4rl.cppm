module;
#include <cstdint>
#include <string>
export module mimic.data:d4rl;

import mimic.core;
import :dataset;

export namespace mimic::data {

/// Reads a D4RL maze2d-style flat HDF5 file (observations (N, 4), actions (N, 2), rewards (N,)
/// or (N, 1), terminals, timeouts; usually gzip-compressed) and splits it into episodes at the
/// `timeouts` flags (at `terminals` when there is no timeouts key). D4RL records are per-step
/// and the record after a timeout repeats a stale observation, so, as qlearning_dataset does,
/// the transition at each timeout is dropped: an episode covering records [a, b] has the
/// transitions a..b-1 and the observations a..b (n_steps + 1 rows). The final segment loses its
/// last record the same way; segments of one record are skipped. terminals become
/// terminations, the last step of every episode is a truncation; infos/goal, infos/qpos and
/// infos/qvel become info columns. Observations stay in the D4RL frame (see
/// d4rl_to_gymnasium_frame). Errors: "dataset <path>: 'rewards' has 99 rows, expected 100".
core::Expected<Dataset> read_d4rl(const std::string& path);

/// Converts D4RL maze2d observations [p, q, vp, vq] (qpos in (row, col) index space) to the
/// Gymnasium-Robotics PointMaze frame for an H x W map (docs/environments.md §4.8):
/// x = q + 0.7 - W/2, y = H/2 - 0.7 - p, vx = vq, vy = -vp. Converts every episode's
/// observations and the infos qpos/qvel/goal columns in place; aborts unless obs_dim is 4.
void d4rl_to_gymnasium_frame(Dataset& dataset, std::int64_t map_rows, std::int64_t map_cols);

}  // namespace mimic::data
