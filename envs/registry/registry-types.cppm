module;
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>
export module mimic.envs.registry:types;

export namespace mimic::envs::registry {

/// How to build an env by name. Zero / empty fields keep the env's defaults.
struct EnvOptions {
  int max_steps = 0;                // > 0 overrides the episode cap (e.g. the course's 200-step pendulum)
  std::vector<std::string> params;  // env-specific "key=value" options; unknown keys are an error
};

/// How to build an env's scripted expert.
struct ExpertOptions {
  std::string mode;          // "" = the env's default mode (EnvInfo::expert_modes[0])
  double noise_sigma = 0.0;  // std of N(0, sigma^2) added to every action component (make_expert: where it is clipped)
};

/// Which physical system an env simulates (what a renderer draws, which state layout it has).
enum class EnvFamily { reacher, inverted_pendulum, point_maze };

/// A maze map (docs/environments.md §4.2-4.3): row i top to bottom, column j left to right, cell (i, j)
/// centred at x = (j + 0.5)·scale − cols·scale/2, y = rows·scale/2 − (i + 0.5)·scale.
struct MazeLayout {
  int rows = 0;
  int cols = 0;
  double scale = 1.0;               // cell size in metres
  std::vector<std::uint8_t> walls;  // (rows x cols) 1 = wall cell
};

/// One key of a dict observation as the env flattens it (Gymnasium-Robotics' Dict spaces).
struct ObsPart {
  std::string name;  // e.g. "observation", "achieved_goal", "desired_goal"
  int dim = 0;       // columns it takes in the flat observation, in this order
};

/// What the registry knows about a name beyond its factory.
struct EnvInfo {
  std::string name;                       // registry name, e.g. "pointmaze-course"
  std::string summary;                    // one line for listings
  EnvFamily family = EnvFamily::reacher;  // the physical system
  MazeLayout maze;                        // point_maze only: the walls
  int goal_offset = -1;                   // index of the goal [x, y] in EnvData::aux; -1 when the env has none
  std::vector<std::string> expert_modes;  // the first is the default; empty when the env has no expert
  std::vector<std::string> params;        // the "key=value" option keys make_env accepts, with their values
  std::vector<ObsPart> obs_layout;        // dict-observation keys in flat order; empty = one flat array
  // Labels a recorded trajectory's route ("left"/"right"/"unknown") from its observations
  // ((T x obs_dim) row-major); empty for envs without routes (only pointmaze-course has them).
  std::function<std::string(std::span<const double> observations, int obs_dim)> route_label;
};

}  // namespace mimic::envs::registry
