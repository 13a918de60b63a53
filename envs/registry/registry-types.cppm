module;
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>
export module mimic.envs.registry:types;
export import :scene;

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

/// One key of a dict observation as the env flattens it (Gymnasium-Robotics' Dict spaces).
struct ObsPart {
  std::string name;  // e.g. "observation", "achieved_goal", "desired_goal"
  int dim = 0;       // columns it takes in the flat observation, in this order
};

/// What the registry knows about a name beyond its factory.
struct EnvInfo {
  std::string name;                       // registry name, e.g. "pointmaze-course"
  std::string summary;                    // one line for listings
  int goal_offset = -1;                   // index of the goal [x, y] in EnvData::aux; -1 when the env has none
  std::vector<std::string> expert_modes;  // the first is the default; empty when the env has no expert
  std::vector<std::string> params;        // the "key=value" option keys make_env accepts, with their values
  std::vector<ObsPart> obs_layout;        // dict-observation keys in flat order; empty = one flat array
  // Labels a recorded trajectory's route ("left"/"right"/"unknown") from its observations
  // ((T x obs_dim) row-major); empty for envs without routes (pointmaze-course has its corridors).
  std::function<std::string(std::span<const double> observations, int obs_dim)> route_label;
  // The env's drawing hook: a new Scene for one video (mimic.envs.render); empty = the env
  // cannot be drawn.
  std::function<std::unique_ptr<Scene>()> make_scene;
};

}  // namespace mimic::envs::registry
