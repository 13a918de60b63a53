module;
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
export module mimic.data:dataset;

import mimic.core;

export namespace mimic::data {

/// Element type an array has in a file. In memory every value is a double, which holds float32
/// exactly, so reading a float32 file and writing it back is bitwise lossless.
enum class Scalar : std::uint8_t {
  f32,  ///< IEEE float32
  f64,  ///< IEEE float64
};

/// A numeric per-episode info column (Minari `infos/<name>`), e.g. goal, qpos, qvel.
struct InfoColumn {
  std::int64_t rows = 0;  // n_steps + 1 (Minari) or n_steps
  std::int64_t dim = 1;   // values per row
  bool flat = false;      // stored 1-d (rows,) instead of (rows, dim); needs dim == 1
  Scalar dtype = Scalar::f64;
  std::vector<double> values;  // (rows x dim)
};

/// One demonstration episode of n_steps transitions.
struct Episode {
  std::int64_t id = 0;
  std::optional<std::int64_t> seed;  // the reset seed, when the episode began with one
  std::vector<double> observations;  // ((n_steps + 1) x obs_dim); (n_steps x obs_dim) when !Dataset::final_observation
  std::vector<double> actions;       // (n_steps x act_dim)
  std::vector<double> rewards;       // (n_steps)
  std::vector<std::uint8_t> terminations;     // (n_steps) 0/1
  std::vector<std::uint8_t> truncations;      // (n_steps) 0/1
  std::vector<std::uint8_t> success;          // (n_steps + 1) reset info then one per step, or empty
  std::map<std::string, InfoColumn> infos;    // other numeric infos/<name>
  std::map<std::string, std::string> labels;  // per-episode string attributes, e.g. "route" -> "left"

  /// Number of transitions (= rewards.size()).
  [[nodiscard]] std::int64_t n_steps() const;
};

/// One key of a dict observation, in the order its columns appear in Episode::observations.
struct ObsKey {
  std::string name;      // "observation", "achieved_goal", nested keys as "a/b"
  std::int64_t dim = 0;  // columns taken by this key
};

/// Dataset-level description (Minari root attributes / metadata.json).
struct Metadata {
  std::string env_name;    // mimic env id, e.g. "reacher-v4"
  std::string dataset_id;  // Minari id, e.g. "mimic/reacher-v4/expert-v0"
  std::string algorithm;   // expert or algorithm that produced the data
  std::string source;      // "mimic collect", "minari", "d4rl", "npz", ...
  std::int64_t obs_dim = 0;
  std::int64_t act_dim = 0;
  std::optional<std::int64_t> seed;          // the collection seed
  Scalar obs_dtype = Scalar::f64;            // file dtype of observations
  Scalar action_dtype = Scalar::f32;         // file dtype of actions
  std::vector<double> action_low;            // (act_dim) or empty = unbounded
  std::vector<double> action_high;           // (act_dim) or empty = unbounded
  std::vector<ObsKey> obs_keys;              // dict-observation layout; empty = one flat array
  std::string env_spec;                      // Gymnasium EnvSpec JSON of the env that made the data ("" = none)
  std::string eval_env_spec;                 // EnvSpec JSON of the env to evaluate on ("" = env_spec)
  std::vector<std::string> requirements;     // pip requirements the specs' entry points need
  std::map<std::string, std::string> extra;  // any other attribute / metadata field, as text
};

/// An in-memory demonstration dataset.
struct Dataset {
  Metadata meta;
  bool final_observation = true;  // episodes hold n_steps + 1 observation rows (false: n_steps rows, e.g. course npz)
  std::vector<Episode> episodes;  // (n_episodes)
};

/// Checks every episode against meta.obs_dim/act_dim and final_observation; the error names the
/// episode and the array ("episode 3: actions has 98 values, expected 49 x 2").
core::Expected<void> validate(const Dataset& dataset);

/// Sum of n_steps over episodes.
std::int64_t total_steps(const Dataset& dataset);

/// (observation, action) training pairs: obs[:-1] with actions per episode (all rows when there
/// is no final observation), row-stacked in episode order, in float32 as the learners train.
struct Pairs {
  std::int64_t n = 0;
  std::int64_t obs_dim = 0;
  std::int64_t act_dim = 0;
  std::vector<float> obs;                  // (n x obs_dim)
  std::vector<float> actions;              // (n x act_dim)
  std::vector<std::int64_t> episode_ends;  // (n_episodes) exclusive end row of each episode
};

/// Flattens the dataset into training pairs.
Pairs training_pairs(const Dataset& dataset);

/// Exclusive cumulative end index of each episode in the flattened transitions (like
/// diffusion-policy's episode_ends): {50, 100, ...}.
std::vector<std::int64_t> episode_ends(const Dataset& dataset);

/// Fails with "dataset <path>: obs_dim 8 != env obs_dim 10" (or act_dim) when the dataset does
/// not fit an environment.
core::Expected<void> check_dims(const Dataset& dataset, std::string_view path, std::int64_t env_obs_dim,
                                std::int64_t env_act_dim);

}  // namespace mimic::data
