/// mimic.data: in-memory demonstration datasets (episodes with observations, actions, rewards,
/// terminations, truncations, infos, labels), their statistics, and readers/writers for the
/// Minari >= 0.5 / 0.4 HDF5 layouts, D4RL maze2d files and NumPy .npz demonstrations.
/// HDF5 is wrapped once, inside this module's implementation, and never exported.
export module mimic.data;
export import :dataset;
export import :stats;
export import :minari;
export import :d4rl;
export import :npz;
export import :io;
