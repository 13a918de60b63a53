module;
#include <cstdint>
#include <cstdio>
#include <optional>
module mimic.learners.cli;
import mimic.core;
import mimic.envs.api;
import mimic.nn;
import mimic.policies;
import mimic.learners.common;

namespace mimic::learners::cli {

bool Monitor::due(int epoch) const { return every > 0 && (epoch + 1) % every == 0; }

core::Expected<void> Monitor::after(int epoch, std::int64_t step, double loss, const char* unit) {
  std::optional<EvalResult> eval;
  if (due(epoch)) {
    eval = evaluate(env, policy, protocol);
    std::fprintf(stderr, "[periodic eval] %s %d step %lld: success rate %s, avg reward %s (%d episodes)\n", unit,
                 epoch + 1, static_cast<long long>(step), python_repr(eval->success_rate).c_str(),
                 python_repr(eval->avg_reward_all).c_str(), eval->episodes);
    if (eval->success_rate > best) {
      best = eval->success_rate;
      if (auto ok = run.save("best.ckpt", policy); !ok) return ok;
      saved_best = true;
    }
  }
  run.metric(step, epoch, loss, eval);
  if (policy.params().all_finite()) {
    last_good.copy_values_from(policy.params());
    last_good_epoch = epoch;
  }
  if (eval) return run.flush_metrics();
  return {};
}

void print_final_summary(const EvalResult& result) {
  std::fputs(episode_lines(result).c_str(), stdout);
  std::fputs(summary_lines(result).c_str(), stdout);
  std::fflush(stdout);
  std::fputs(routes_line(result).c_str(), stderr);
}

}  // namespace mimic::learners::cli
