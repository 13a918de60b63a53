module;
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
module mimic.learners.cli;
import mimic.core;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.plot;

namespace mimic::learners::cli {

std::string RunFolder::path(const std::string& name) const { return dir + "/" + name; }

void RunFolder::metric(std::int64_t step, int epoch, double loss, std::optional<EvalResult> eval) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld,%d,%.9g,", static_cast<long long>(step), epoch, loss);
  metrics += buf;
  if (eval) {
    std::snprintf(buf, sizeof buf, "%.9g,%.9g", eval->success_rate, eval->avg_reward_all);
    metrics += buf;
  } else {
    metrics += ",";
  }
  metrics += "\n";
}

core::Expected<void> RunFolder::flush_metrics() const { return write_text_atomic(path("metrics.csv"), metrics); }

core::Expected<void> RunFolder::save(const std::string& name, const policies::Policy& policy) const {
  return policies::save_policy(path(name), policy, meta);
}

core::Expected<RunFolder> open_run_folder(const std::string& dir, const RunPlan& plan, const Config& c,
                                          int episode_length, std::uint64_t seed) {
  RunFolder run;
  run.dir = dir;
  std::error_code ec;
  std::filesystem::create_directories(run.dir, ec);
  if (ec)
    return core::make_error(core::ErrorCode::io, "cannot create run folder: " + ec.message()).with_context(run.dir);
  run.meta = {{"env", plan.env},
              {"algo", plan.algo},
              {"episode_length", std::to_string(episode_length)},
              {"eval_deterministic", c.boolean("eval_deterministic") ? "true" : "false"},
              {"eval_success", c.text("eval_success")},
              {"eval_episodes", std::to_string(c.integer("eval_episodes"))},
              {"seed", std::to_string(seed)},
              {"course", plan.course}};
  return run;
}

core::Expected<void> write_run_config(const RunFolder& run, const RunPlan& plan,
                                      const policies::PolicySpec& architecture, const Config& c) {
  const std::string json = "{\n  \"env\": \"" + plan.env + "\",\n  \"algo\": \"" + plan.algo + "\",\n  \"policy\": \"" +
                           plan.policy + "\",\n  \"course\": \"" + plan.course +
                           "\",\n  \"architecture\": " + policies::spec_to_json(architecture) +
                           ",\n  \"config\": " + c.to_json() + "\n}\n";
  return write_text_atomic(run.path("config.json"), json);
}

core::Expected<void> write_final_eval(RunFolder& run, std::int64_t step, const EvalResult& result, std::uint64_t seed) {
  run.metric(step, -1, std::nan(""), result);
  if (auto ok = run.flush_metrics(); !ok) return ok;
  return write_text_atomic(run.path("eval.json"), eval_json(result, seed));
}

void write_run_plots_or_warn(const RunFolder& run) {
  if (auto ok = plot::write_run_plots(run.dir); !ok) {
    std::fprintf(stderr, "warning: %s\n", ok.error().describe().c_str());
  }
}

}  // namespace mimic::learners::cli
