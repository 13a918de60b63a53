module;
#include <string>
#include <vector>
export module mimic.learners.common:aliases;
import mimic.core;
import :keys;

export namespace mimic::learners {

/// What a training command resolves to before anything runs: env, algorithm, policy class and
/// the default table the config starts from (a course handout's, or mimic's generic one).
struct RunPlan {
  std::string env;                   // registry name, e.g. "reacher-v4"
  std::string algo;                  // bc | dagger | reinforce
  std::string policy;                // mlp | gaussian | autoregressive
  std::vector<KeyDefault> defaults;  // config defaults (the course table) applied over algo_keys
  std::string handout_checkpoint;    // the handout's checkpoint name ("bc_final"), empty for plain train
  std::string run_name;              // default run folder name under runs/
  std::string course;                // "579", "571" or "" (plain `mimic train` off the course tables)
};

/// The flags of `mimic main` that select the run (the handouts' launcher arguments).
struct MainArgs {
  std::string env;     // 579: reacher | pointmaze (empty with --task)
  std::string train;   // 579: behavior_cloning | dagger
  std::string policy;  // 579: gaussian | autoregressive
  std::string task;    // 571: behavior_cloning | dagger | policy_gradient (empty for 579)
  std::string preset;  // "" or "handout" (571 DAgger: the exact 3 x 1000 / 400-epoch setting)
};

/// Resolves `mimic main` flags to a plan. 579: reacher → reacher-v4, pointmaze → pointmaze-course;
/// 571: reacher-v4 (BC, DAgger) and inverted-pendulum-v4 capped at 200 steps (policy gradient).
/// Unknown values are errors listing the valid ones.
core::Expected<RunPlan> resolve_main(const MainArgs& args);
/// The 579 handouts' checkpoint name of `mimic main --env ENV --train TRAIN --policy POLICY`:
/// "POLICY_ENV_TRAIN_final" (ENV as typed: reacher | pointmaze), shared with the diffusion alias.
std::string handout_checkpoint_name(const std::string& policy, const std::string& env, const std::string& train);

/// The plan of `mimic train --env E --algo A --policy P`: the course table when (E, A, P) is a
/// course setting (so `mimic train` and `mimic main` agree), otherwise mimic's generic defaults.
core::Expected<RunPlan> resolve_train(const std::string& env, const std::string& algo, const std::string& policy,
                                      const std::string& preset = "");

}  // namespace mimic::learners
