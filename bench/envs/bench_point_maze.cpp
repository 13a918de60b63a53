// env_step/pointmaze-<map>/<n_envs>: the PointMaze envs on uniform random actions in [−1, 1]
// with auto-reset (the v3 envs are continuing tasks, so episodes end at the 300/600/800-step
// cap; the course env also ends on reaching its goal, which random actions rarely do).
#include "env_bench.h"

#include <memory>
#include <string>
import mimic.envs.api;
import mimic.envs.point_maze;

namespace {

namespace pm = mimic::envs::point_maze;

const bool kRegistered = [] {
  for (const char* name :
       {"pointmaze-umaze", "pointmaze-open", "pointmaze-medium", "pointmaze-large", "pointmaze-course"}) {
    for (const int n : {1, 64}) {
      const std::string env = name;
      benchmark::RegisterBenchmark(envbench::bench_name(env, n).c_str(), [env, n](benchmark::State& state) {
        const auto model = std::move(pm::make_point_maze_env(env).value());
        envbench::run_env_step(state, *model, n, 1.0);
      });
    }
  }
  return true;
}();

}  // namespace
