#include "env_bench.h"

#include <memory>
#include <string>
import mimic.envs.api;
import mimic.envs.maniskill;

namespace {

namespace ms = mimic::envs::maniskill;

// env_step/pushcube/<n>, env_step/pickcube/<n>: pd_ee_delta_pos (the demos' and the IL baselines'
// mode; ManiSkill's own cost is dominated by this controller's IK) on random actions, the whole
// control step (CLIK, five Bullet steps, observation, reward) and auto-resets at the 50-step cap;
// bench/peers/maniskill_env_peer.py times ManiSkill 3.0.1's CPU env the same way.
const bool kRegistered = [] {
  for (const ms::Task task : {ms::Task::push_cube, ms::Task::pick_cube}) {
    for (const int n : {1, 64}) {
      const std::string env(ms::task_name(task));
      benchmark::RegisterBenchmark(envbench::bench_name(env, n).c_str(), [task, n](benchmark::State& state) {
        ms::ManiSkillOptions options;
        options.task = task;
        options.control_mode = ms::ControlMode::pd_ee_delta_pos;
        const auto model = ms::make_maniskill_env(options);
        envbench::run_env_step(state, *model, n, 1.0);
      });
    }
  }
  return true;
}();

}  // namespace
