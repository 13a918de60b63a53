// Loads a policy checkpoint written by `mimic train` and runs act() in a control loop, using
// mimic as an installed library (find_package(mimic) + import). The loop is a stand-in for a
// caller's own simulator: each observation is nudged by the previous action, so act() sees
// changing inputs, and every EPISODE steps the simulator "resets" (fresh random observations).
// Any checkpoint kind works, diffusion included: a stateful policy is told at each episode start
// (begin_episodes), and a diffusion policy samples with the sampler its run evaluated with.
// Exit status: 0 ok, 1 a non-finite action, 2 bad input (missing/corrupt checkpoint, bad arguments).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <numeric>
#include <string>
#include <vector>
import mimic.core;
import mimic.checkpoint;
import mimic.policies;

namespace pol = mimic::policies;
using Metadata = std::map<std::string, std::string>;

namespace {

std::string lookup(const Metadata& meta, const std::string& key, const std::string& fallback) {
  const auto it = meta.find(key);
  return it == meta.end() || it->second.empty() ? fallback : it->second;
}

// A diffusion checkpoint records its run's evaluation sampler in the metadata (eval_sampler,
// eval_sampling_steps, eval_bf16 — what `mimic eval` uses when given no sampler flags); a freshly
// loaded policy would otherwise sample with DDPM over all training steps.
mimic::core::Expected<void> configure_sampler(pol::DiffusionPolicy& dp, const Metadata& meta) {
  auto kind = pol::parse_sampler(lookup(meta, "eval_sampler", "ddpm"));
  if (!kind) return kind.error();
  const int steps = std::atoi(lookup(meta, "eval_sampling_steps", "10").c_str());
  if (steps < 1 || steps > dp.spec().num_train_steps)
    return mimic::core::make_error(
        mimic::core::ErrorCode::corrupt,
        "eval_sampling_steps " + std::to_string(steps) + " is outside 1.." + std::to_string(dp.spec().num_train_steps));
  dp.set_sampler(*kind, steps);
  dp.set_bf16(lookup(meta, "eval_bf16", "false") == "true");
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 5) {
    std::fprintf(stderr,
                 "usage: embed CHECKPOINT [STEPS=1000] [BATCH=8] [EPISODE=the run's episode_length, else 100]\n");
    return 2;
  }
  const int steps = argc > 2 ? std::atoi(argv[2]) : 1000;
  const int batch = argc > 3 ? std::atoi(argv[3]) : 8;
  const int episode_arg = argc > 4 ? std::atoi(argv[4]) : 0;
  if (steps <= 0 || batch <= 0 || (argc > 4 && episode_arg <= 0)) {
    std::fprintf(stderr, "embed: STEPS, BATCH and EPISODE must be positive\n");
    return 2;
  }
  // read_checkpoint + from_checkpoint is load_policy, keeping the metadata the sampler needs.
  const std::string path = argv[1];
  auto ckpt = mimic::checkpoint::read_checkpoint(path);
  if (!ckpt) {
    std::fprintf(stderr, "%s\n", ckpt.error().describe().c_str());
    return 2;
  }
  auto loaded = pol::from_checkpoint(*ckpt);
  if (!loaded) {
    std::fprintf(stderr, "%s\n", loaded.error().with_context("checkpoint " + path).describe().c_str());
    return 2;
  }
  pol::Policy& policy = **loaded;
  const int od = policy.spec().obs_dim, ad = policy.spec().act_dim;
  std::printf("loaded %s: %s, obs_dim %d, act_dim %d, %zu parameter floats\n", path.c_str(),
              pol::describe(policy.spec()).c_str(), od, ad, policy.params().slab_size());
  if (policy.spec().kind == pol::PolicyKind::diffusion) {
    auto& dp = static_cast<pol::DiffusionActor&>(policy).diffusion();
    if (auto ok = configure_sampler(dp, ckpt->metadata); !ok) {
      std::fprintf(stderr, "%s\n", ok.error().with_context("checkpoint " + path).describe().c_str());
      return 2;
    }
    std::printf("%s, sampler %s %zu steps\n", pol::describe(dp.spec()).c_str(),
                std::string(pol::sampler_name(dp.plan().kind)).c_str(), dp.plan().timesteps.size());
  }
  const int episode =
      episode_arg > 0 ? episode_arg : std::atoi(lookup(ckpt->metadata, "episode_length", "100").c_str());
  if (episode <= 0) {
    std::fprintf(stderr, "embed: checkpoint %s has episode_length %d\n", path.c_str(), episode);
    return 2;
  }

  // One random stream per batch row, so row i's actions do not depend on the batch size. Row i
  // stays bound to one simulated env for the whole run, as a stateful policy requires.
  mimic::core::Rng root(42);
  std::vector<mimic::core::Rng> rngs;
  for (int i = 0; i < batch; ++i) rngs.push_back(root.split(static_cast<std::uint64_t>(i)));
  std::vector<double> obs(static_cast<std::size_t>(batch) * od), act(static_cast<std::size_t>(batch) * ad);
  std::vector<int> all_rows(static_cast<std::size_t>(batch));
  std::iota(all_rows.begin(), all_rows.end(), 0);

  const auto mode = policy.spec().kind == pol::PolicyKind::mlp ? pol::ActMode::deterministic : pol::ActMode::sample;
  double sum_abs = 0.0;
  int episodes = 0;
  for (int t = 0; t < steps; ++t) {
    if (t % episode == 0) {  // every row's env resets: new observations, and the policy forgets its history
      for (auto& o : obs) o = root.uniform(-0.5, 0.5);
      policy.begin_episodes(batch, all_rows);
      ++episodes;
    }
    policy.act(obs, batch, act, mode, rngs);
    for (double a : act) {
      if (!std::isfinite(a)) {
        std::fprintf(stderr, "embed: non-finite action at step %d\n", t);
        return 1;
      }
      sum_abs += std::abs(a);
    }
    for (int i = 0; i < batch; ++i)
      for (int d = 0; d < od; ++d) {
        double& o = obs[static_cast<std::size_t>(i) * od + d];
        o = 0.95 * o + 0.05 * std::tanh(act[static_cast<std::size_t>(i) * ad + d % ad]);
      }
  }
  if (policy.spec().kind == pol::PolicyKind::diffusion) {
    const auto& dp = static_cast<const pol::DiffusionActor&>(policy).diffusion();
    std::printf("diffusion: %lld chunks sampled in %lld batched network calls\n",
                static_cast<long long>(dp.chunks_sampled()), static_cast<long long>(dp.network_calls()));
  }
  // A one-row batch is a new episode for a stateful policy (begin_episodes says so explicitly).
  std::vector<double> zero(static_cast<std::size_t>(od), 0.0), a0(static_cast<std::size_t>(ad));
  const int row0 = 0;
  policy.begin_episodes(1, {&row0, 1});
  policy.act(zero, 1, a0, pol::ActMode::deterministic, {});
  for (double a : a0)
    if (!std::isfinite(a)) {
      std::fprintf(stderr, "embed: non-finite deterministic action at obs = 0\n");
      return 1;
    }
  std::printf("act() x %d steps x %d rows: mean |action| %.6f\n", steps, batch,
              sum_abs / (static_cast<double>(steps) * batch * ad));
  std::printf("episodes: %d per row, %d steps each, %s\n", episodes, episode,
              policy.stateful() ? "policy state reset at each start" : "stateless policy");
  std::printf("deterministic action at obs = 0:");
  for (double a : a0) std::printf(" %.9g", a);
  std::printf("\n");
  return 0;
}
