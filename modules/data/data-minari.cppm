module;
#include <cstdint>
#include <string>
#include <vector>
export module mimic.data:minari;

import mimic.core;
import :dataset;

export namespace mimic::data {

/// Options shared by the dataset readers.
struct ReadOptions {
  std::vector<std::string>
      obs_keys;                    // dict observations: keys to keep, in this column order; empty = all, sorted by name
  std::int64_t max_episodes = -1;  // read only the first k episodes; -1 = all
};

/// Reads a Minari dataset: `path` is a main_data.hdf5 file, its data/ directory, or the dataset
/// directory D holding data/main_data.hdf5. Minari >= 0.5 metadata come from the sibling
/// metadata.json; without it (Minari 0.4, or a bare mimic file) from the root attributes.
/// Episode groups are opened by constructed name episode_0 ... episode_{E-1} (E from the
/// metadata, else every episode_<n> sorted numerically). Dict observations are concatenated
/// column-wise (see ReadOptions::obs_keys; the layout is returned in meta.obs_keys). Every array
/// is checked for dtype and length; errors are "dataset <path>: episode_3: 'actions' has ...".
core::Expected<Dataset> read_minari(const std::string& path, const ReadOptions& options = {});

/// Writes the Minari >= 0.5 main-data layout to one HDF5 file, atomically: root groups
/// episode_{k} (k = 0..E-1; Episode::id is renumbered) with observations (a group when
/// meta.obs_keys is set), actions, rewards, terminations, truncations (bool as h5py's enum over
/// int8), infos/success and infos/<name>; episode attributes id, total_steps, seed,
/// rewards_sum/mean/std/max/min and one string attribute per label; metadata as root
/// attributes (Minari 0.4 style, so the file alone describes itself).
core::Expected<void> write_minari_hdf5(const std::string& path, const Dataset& dataset);

/// Writes a directory Minari's own loader opens (minari.MinariDataset(dir + "/data")):
/// dir/data/main_data.hdf5 and dir/data/metadata.json. Needs final observations.
core::Expected<void> write_minari_dir(const std::string& dir, const Dataset& dataset);

/// The metadata.json text write_minari_dir writes (docs/data_formats.md §3.1 fields; the space values
/// are JSON strings containing JSON, with Python's bare -Infinity/Infinity tokens).
std::string minari_metadata_json(const Dataset& dataset, std::uint64_t hdf5_bytes);

}  // namespace mimic::data
