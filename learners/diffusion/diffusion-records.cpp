module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <system_error>
#include <utility>
module mimic.learners.diffusion;
import mimic.core;
import mimic.checkpoint;
import mimic.envs.registry;
import mimic.policies;

namespace mimic::learners::diffusion {

namespace {

constexpr const char* kHeader = "step,epoch,loss,eval_success,eval_reward\n";

std::string g9(double v) {  // the %.9g cells of train-run.cpp (NaN → "nan")
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Atomic small-file write (temp + fsync + rename), so a killed run never leaves half a file.
core::Expected<void> write_atomic(const std::string& path, const std::string& text) {
  return checkpoint::write_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

}  // namespace

Records::Records(std::string dir) : dir_(std::move(dir)), csv_(kHeader) {}

void Records::set_cadence(std::int64_t every, std::int64_t per_epoch) {
  every_ = std::max<std::int64_t>(every, 1);
  per_epoch_ = std::max<std::int64_t>(per_epoch, 1);
}

void Records::step(std::int64_t step, double loss) {
  sum_ += loss;
  ++n_;
  if (step % every_ != 0) return;
  csv_ += std::to_string(step) + "," + std::to_string((step - 1) / per_epoch_) + "," + g9(sum_ / n_) + ",,\n";
  sum_ = 0;
  n_ = 0;
}

core::Expected<void> Records::eval(std::int64_t step, double success_rate, double avg_reward) {
  const std::string cells = g9(success_rate) + "," + g9(avg_reward) + "\n";
  // The last row is this step's loss row when the evaluation falls on a row boundary.
  const auto start = csv_.rfind('\n', csv_.size() - 2) + 1;
  const std::string prefix = std::to_string(step) + ",";
  if (csv_.compare(start, prefix.size(), prefix) == 0 && csv_.ends_with(",,\n")) {
    csv_.resize(csv_.size() - 2);
    csv_ += cells;
  } else {
    // Between row boundaries the evaluation's row carries the running mean of the row in progress
    // (so the loss curve has no gap there); that row still averages all its steps, so per-epoch
    // rows equal the printed "epoch k loss" lines.
    csv_ += prefix + std::to_string((step - 1) / per_epoch_) + "," + (n_ > 0 ? g9(sum_ / n_) : "") + "," + cells;
  }
  return flush();
}

core::Expected<void> Records::final_eval(double success_rate, double avg_reward) {
  csv_ += "-1,-1," + g9(std::nan("")) + "," + g9(success_rate) + "," + g9(avg_reward) + "\n";
  return flush();
}

core::Expected<void> Records::flush() const { return write_atomic(dir_ + "/metrics.csv", csv_); }

void Records::restore(std::string csv, double pending_sum, std::int64_t pending_count) {
  csv_ = std::move(csv);
  sum_ = pending_sum;
  n_ = pending_count;
}

std::int64_t metrics_every(std::int64_t total, std::int64_t per_epoch, bool epoch_based) {
  if (epoch_based) return std::max<std::int64_t>(per_epoch, 1);
  return std::clamp<std::int64_t>(total / 20, 1, 500);
}

std::string run_config_json(const CliArgs& a, const RunOptions& o) {
  const auto& r = o.recipe;
  nlohmann::ordered_json c;
  c["recipe"] = r.name;
  c["epochs"] = r.epochs;
  c["total_iters"] = r.total_iters;
  c["batch_size"] = r.batch_size;
  c["lr"] = r.lr;
  c["beta1"] = r.beta1;
  c["beta2"] = r.beta2;
  c["weight_decay"] = r.weight_decay;
  c["warmup_steps"] = r.warmup_steps;
  c["warmup_fraction"] = r.warmup_fraction;
  c["drop_last"] = r.drop_last;
  c["ema"] = r.ema;
  c["obs_horizon"] = r.obs_horizon;
  c["pred_horizon"] = r.pred_horizon;
  c["action_horizon"] = r.action_horizon;
  c["embed_dim"] = r.embed_dim;
  c["down_dims"] = r.down_dims;
  c["beta_schedule"] = std::string(policies::beta_schedule_name(r.schedule));
  c["clip_sample"] = r.clip_sample;
  c["windowing"] = r.windowing == Windowing::course ? "course" : "maniskill";
  c["minmax_normalize"] = r.minmax_normalize;
  c["eval_every"] = r.eval_every;
  c["expert_episodes"] = o.demo_episodes;
  c["expert_mode"] = o.expert_mode;
  c["eval_episodes"] = o.eval_episodes;
  c["periodic_eval_episodes"] = o.periodic_eval_episodes;
  c["eval_every_episodes"] = o.periodic_eval_episodes;  // the name mimic.learners.plot reads
  c["sampler"] = std::string(policies::sampler_name(o.sampler));
  c["sampling_steps"] = o.sampling_steps;
  c["bf16"] = o.bf16;
  c["seed"] = o.seed;
  nlohmann::ordered_json j;
  j["env"] = o.env;
  j["algo"] = "diffusion";
  j["policy"] = "diffusion";
  j["course"] = a.alias ? "579" : "";
  if (auto env = envs::registry::make_env(o.env)) {
    const auto& es = (*env)->spec();
    j["architecture"] = nlohmann::ordered_json::parse(
        policies::diffusion_spec_to_json(spec_for(r, es.obs_dim, es.act_dim)), nullptr, false);
  }
  j["config"] = c;
  j["sets"] = a.sets;
  j["resume_every"] = a.resume_every;
  return j.dump(2) + "\n";
}

core::Expected<void> write_run_config(const CliArgs& a, const RunOptions& o) {
  return write_atomic(o.out_dir + "/config.json", run_config_json(a, o));
}

}  // namespace mimic::learners::diffusion
