module;
#include <cstdint>
#include <string>
#include <vector>
export module mimic.learners.diffusion:cli;

// Entry points for the `mimic` executable: `mimic train --algo diffusion --policy diffusion`, the
// handout alias `mimic main --env pointmaze --train diffusion --policy diffusion`, and evaluating a
// saved diffusion checkpoint. Flags arrive parsed; these functions print and return exit codes.
export namespace mimic::learners::diffusion {

/// Flags of a diffusion training command.
struct CliArgs {
  std::string env;                  // registry name (main: "pointmaze" → pointmaze-course, "reacher" → reacher-v4)
  std::string recipe;               // "course" | "maniskill"; "" = course on pointmaze-course, maniskill elsewhere
  std::string sampler = "ddpm";     // evaluation sampler: ddpm | ddim
  int sampling_steps = 10;          // DDIM steps
  int expert_episodes = -1;         // demonstrations (-1 = the default for the env)
  std::uint64_t seed = 0;
  std::string out;                  // run folder ("" = runs/<name>)
  std::vector<std::string> sets;    // key=value overrides (see diffusion_config_keys)
  bool alias = false;               // invoked as the handout's `mimic main` command
};

/// "key  default  meaning" lines for --help-config.
std::string diffusion_config_keys();
/// Trains and evaluates; handout lines and the summary on stdout, progress on stderr. Returns 0,
/// or 2 with one line on stderr for bad input (unknown env, recipe, sampler or --set key).
int run_cli(const CliArgs& args);
/// Evaluates a saved diffusion checkpoint on `env` (or the one it was trained on when empty).
int eval_cli(const std::string& checkpoint, const std::string& env, int episodes, std::uint64_t seed,
             const std::string& sampler, int sampling_steps);

}  // namespace mimic::learners::diffusion
