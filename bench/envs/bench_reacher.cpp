#include "env_bench.h"

#include <memory>
#include <string>
import mimic.envs.api;
import mimic.envs.reacher;

namespace {

namespace rc = mimic::envs::reacher;

const bool kRegistered = [] {
  for (const auto version : {rc::Version::v5, rc::Version::v4}) {
    for (const int n : {1, 64}) {
      const std::string env = version == rc::Version::v5 ? "reacher" : "reacher-v4";
      benchmark::RegisterBenchmark(envbench::bench_name(env, n).c_str(), [version, n](benchmark::State& state) {
        rc::ReacherOptions options;
        options.version = version;
        const auto model = rc::make_reacher(options);
        envbench::run_env_step(state, *model, n, 1.0);
      });
    }
  }
  return true;
}();

}  // namespace
