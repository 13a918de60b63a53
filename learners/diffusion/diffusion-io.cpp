module;
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>
module mimic.learners.diffusion;
import mimic.core;
import mimic.checkpoint;
import mimic.policies;

// A diffusion checkpoint: the evaluation weights (EMA when trained with it) under the reference
// state_dict names, the raw weights beside them as "raw.<name>" (MS-DP saves agent and
// ema_agent), the min–max statistics as normalisation tensors, and the spec as JSON.
namespace mimic::learners::diffusion {

namespace {

std::string spec_json(const policies::DiffusionSpec& s) {
  nlohmann::json j;
  j["kind"] = "diffusion";
  j["obs_dim"] = s.obs_dim;
  j["act_dim"] = s.act_dim;
  j["obs_horizon"] = s.obs_horizon;
  j["pred_horizon"] = s.pred_horizon;
  j["action_horizon"] = s.action_horizon;
  j["embed_dim"] = s.embed_dim;
  j["down_dims"] = s.down_dims;
  j["kernel"] = s.kernel;
  j["groups"] = s.groups;
  j["num_train_steps"] = s.num_train_steps;
  j["beta_schedule"] = std::string(policies::beta_schedule_name(s.schedule));
  j["clip_sample"] = s.clip_sample;
  j["variant"] = s.variant == policies::DdpmVariant::course ? "course" : "diffusers";
  return j.dump();
}

void add_stats(checkpoint::Checkpoint& ck, const std::string& name, const std::vector<float>& v) {
  if (!v.empty())
    ck.normalization.push_back(
        checkpoint::NamedTensor::from_f32(name, {static_cast<std::int64_t>(v.size())}, std::span<const float>(v)));
}

std::vector<float> get_stats(const checkpoint::Checkpoint& ck, const std::string& name) {
  const auto* t = checkpoint::find_tensor(ck.normalization, name);
  if (t == nullptr) return {};
  const auto f = t->f32();
  return {f.begin(), f.end()};
}

}  // namespace

core::Expected<void> save_policy(const std::string& path, const policies::DiffusionPolicy& policy,
                                 std::span<const float> raw) {
  checkpoint::Checkpoint ck;
  const auto& ps = policy.params();
  for (const auto& info : ps.infos()) {
    std::vector<std::int64_t> shape(info.shape.begin(), info.shape.end());
    ck.parameters.push_back(
        checkpoint::NamedTensor::from_f32(info.name, shape, ps.values().subspan(info.offset, info.size)));
    if (!raw.empty())
      ck.parameters.push_back(checkpoint::NamedTensor::from_f32("raw." + info.name, shape, raw.subspan(info.offset, info.size)));
  }
  const auto& s = policy.spec();
  add_stats(ck, "state.min", s.obs_min);
  add_stats(ck, "state.max", s.obs_max);
  add_stats(ck, "action.min", s.act_min);
  add_stats(ck, "action.max", s.act_max);
  ck.architecture = spec_json(s);
  ck.metadata["algo"] = "diffusion";
  return checkpoint::write_checkpoint(path, ck);
}

core::Expected<std::unique_ptr<policies::DiffusionPolicy>> load_policy(const std::string& path) {
  auto ck = checkpoint::read_checkpoint(path);
  if (!ck) return ck.error();
  policies::DiffusionSpec s;
  try {
    const auto j = nlohmann::json::parse(ck->architecture);
    if (j.value("kind", "") != "diffusion")
      return core::make_error(core::ErrorCode::invalid_argument, "checkpoint " + path + ": not a diffusion policy");
    s.obs_dim = j.at("obs_dim");
    s.act_dim = j.at("act_dim");
    s.obs_horizon = j.at("obs_horizon");
    s.pred_horizon = j.at("pred_horizon");
    s.action_horizon = j.at("action_horizon");
    s.embed_dim = j.at("embed_dim");
    s.down_dims = j.at("down_dims").get<std::vector<int>>();
    s.kernel = j.at("kernel");
    s.groups = j.at("groups");
    s.num_train_steps = j.at("num_train_steps");
    auto sched = policies::parse_beta_schedule(j.at("beta_schedule").get<std::string>());
    if (!sched) return sched.error();
    s.schedule = *sched;
    s.clip_sample = j.at("clip_sample");
    s.variant = j.at("variant").get<std::string>() == "course" ? policies::DdpmVariant::course
                                                               : policies::DdpmVariant::diffusers;
  } catch (const std::exception& e) {
    return core::make_error(core::ErrorCode::invalid_argument, "checkpoint " + path + ": bad architecture: " + e.what());
  }
  s.obs_min = get_stats(*ck, "state.min");
  s.obs_max = get_stats(*ck, "state.max");
  s.act_min = get_stats(*ck, "action.min");
  s.act_max = get_stats(*ck, "action.max");
  if (auto ok = policies::validate(s); !ok) return ok.error();
  auto policy = std::make_unique<policies::DiffusionPolicy>(s);
  auto& ps = policy->params();
  for (const auto& info : ps.infos()) {
    const auto* t = checkpoint::find_tensor(ck->parameters, info.name);
    if (t == nullptr || static_cast<std::size_t>(t->numel()) != info.size)
      return core::make_error(core::ErrorCode::invalid_argument,
                              "checkpoint " + path + ": parameter '" + info.name + "' missing or of the wrong size");
    const auto f = t->f32();
    std::copy(f.begin(), f.end(), ps.values().begin() + static_cast<std::ptrdiff_t>(info.offset));
  }
  return policy;
}

}  // namespace mimic::learners::diffusion
