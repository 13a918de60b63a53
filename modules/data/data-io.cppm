module;
#include <string>
export module mimic.data:io;

import mimic.core;
import :dataset;
import :minari;

export namespace mimic::data {

/// A demonstration file layout mimic reads.
enum class Format {
  minari,  ///< Minari >= 0.5 or 0.4 main-data layout (also what mimic writes)
  d4rl,    ///< D4RL flat datasets at the HDF5 root
  npz,     ///< NumPy .npz with observations/actions arrays
};

/// Detects the layout of `path`: a directory or an HDF5 file with episode_<n> groups → minari,
/// an HDF5 file with a root `observations` dataset → d4rl, a zip archive → npz.
core::Expected<Format> detect_format(const std::string& path);

/// Reads any supported layout (what `--dataset` accepts): detect_format then read_minari,
/// read_d4rl or read_npz_dataset. Errors are one line beginning "dataset <path>: ".
core::Expected<Dataset> read_dataset(const std::string& path, const ReadOptions& options = {});

}  // namespace mimic::data
