// Loads a policy checkpoint written by `mimic train` and runs act() in a control loop, using
// mimic as an installed library (find_package(mimic) + import). The loop is a stand-in for a
// caller's own simulator: each observation is nudged by the previous action, so act() sees
// changing inputs. Exit status: 0 ok, 2 bad input (missing/corrupt checkpoint, bad arguments).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>
import mimic.core;
import mimic.policies;

namespace pol = mimic::policies;

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: embed CHECKPOINT [STEPS=1000] [BATCH=8]\n");
    return 2;
  }
  const int steps = argc > 2 ? std::atoi(argv[2]) : 1000;
  const int batch = argc > 3 ? std::atoi(argv[3]) : 8;
  if (steps <= 0 || batch <= 0) {
    std::fprintf(stderr, "embed: STEPS and BATCH must be positive\n");
    return 2;
  }
  auto loaded = pol::load_policy(argv[1]);
  if (!loaded) {
    std::fprintf(stderr, "%s\n", loaded.error().describe().c_str());
    return 2;
  }
  pol::Policy& policy = **loaded;
  const int od = policy.spec().obs_dim, ad = policy.spec().act_dim;
  std::printf("loaded %s: %s, obs_dim %d, act_dim %d, %zu parameter floats\n", argv[1], pol::describe(policy.spec()).c_str(),
              od, ad, policy.params().slab_size());

  // One random stream per batch row, so row i's actions do not depend on the batch size.
  mimic::core::Rng root(42);
  std::vector<mimic::core::Rng> rngs;
  for (int i = 0; i < batch; ++i) rngs.push_back(root.split(static_cast<std::uint64_t>(i)));
  std::vector<double> obs(static_cast<std::size_t>(batch) * od), act(static_cast<std::size_t>(batch) * ad);
  for (auto& o : obs) o = root.uniform(-0.5, 0.5);

  const auto mode = policy.spec().kind == pol::PolicyKind::mlp ? pol::ActMode::deterministic : pol::ActMode::sample;
  double sum_abs = 0.0;
  for (int t = 0; t < steps; ++t) {
    policy.act(obs, batch, act, mode, rngs);
    for (int i = 0; i < batch; ++i) {
      for (int d = 0; d < od; ++d) {
        const double a = act[static_cast<std::size_t>(i) * ad + d % ad];
        if (!std::isfinite(a)) {
          std::fprintf(stderr, "embed: non-finite action at step %d\n", t);
          return 1;
        }
        double& o = obs[static_cast<std::size_t>(i) * od + d];
        o = 0.95 * o + 0.05 * std::tanh(a);
      }
    }
    for (double a : act) sum_abs += std::abs(a);
  }
  std::vector<double> zero(static_cast<std::size_t>(od), 0.0), a0(static_cast<std::size_t>(ad));
  policy.act(zero, 1, a0, pol::ActMode::deterministic, {});
  std::printf("act() x %d steps x %d rows: mean |action| %.6f\n", steps, batch,
              sum_abs / (static_cast<double>(steps) * batch * ad));
  std::printf("deterministic action at obs = 0:");
  for (double a : a0) std::printf(" %.9g", a);
  std::printf("\n");
  return 0;
}
