#include "env_bench.h"

#include <memory>
#include <string>
import mimic.envs.api;
import mimic.envs.inverted_pendulum;

namespace {

namespace ip = mimic::envs::inverted_pendulum;

// Actions uniform in +-0.3 (a tenth of the +-3 box), so episodes last long enough to matter.
const bool kRegistered = [] {
  for (const auto version : {ip::Version::v5, ip::Version::v4}) {
    for (const int n : {1, 64}) {
      const std::string env = version == ip::Version::v5 ? "inverted-pendulum" : "inverted-pendulum-v4";
      benchmark::RegisterBenchmark(envbench::bench_name(env, n).c_str(), [version, n](benchmark::State& state) {
        const auto model = ip::make_inverted_pendulum(1000, version);
        envbench::run_env_step(state, *model, n, 0.1);
      });
    }
  }
  return true;
}();

}  // namespace
