module;
#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>
module mimic.policies;
import mimic.core;
import mimic.checkpoint;

// The diffusion checkpoint (see diffusion_to_checkpoint). Written by `mimic train --algo
// diffusion`, read by every command that takes --checkpoint through from_checkpoint().
namespace mimic::policies {

namespace {

using checkpoint::NamedTensor;
using core::ErrorCode;
using core::make_error;

void add_stats(checkpoint::Checkpoint& ck, const std::string& name, const std::vector<float>& v) {
  if (!v.empty())
    ck.normalization.push_back(
        NamedTensor::from_f32(name, {static_cast<std::int64_t>(v.size())}, std::span<const float>(v)));
}

core::Expected<std::vector<float>> get_stats(const checkpoint::Checkpoint& ck, const std::string& name, int dim) {
  const auto* t = checkpoint::find_tensor(ck.normalization, name);
  if (t == nullptr) return std::vector<float>{};
  if (t->dtype != checkpoint::DType::f32 || t->numel() != dim)
    return make_error(ErrorCode::corrupt,
                      "normalisation tensor " + name + " must be " + std::to_string(dim) + " float32 values");
  const auto f = t->f32();
  return std::vector<float>(f.begin(), f.end());
}

}  // namespace

std::string diffusion_spec_to_json(const DiffusionSpec& s) {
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
  j["beta_schedule"] = std::string(beta_schedule_name(s.schedule));
  j["clip_sample"] = s.clip_sample;
  j["variant"] = s.variant == DdpmVariant::course ? "course" : "diffusers";
  return j.dump();
}

core::Expected<DiffusionSpec> diffusion_spec_from_json(std::string_view text) {
  const auto j = nlohmann::json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    return make_error(ErrorCode::corrupt, "diffusion architecture: not a JSON object");
  if (j.value("kind", "") != "diffusion")
    return make_error(ErrorCode::mismatch, "architecture is not a diffusion policy");
  DiffusionSpec s;
  std::string field;
  try {
    auto get_int = [&](const char* key, int& out) {
      field = key;
      out = j.at(key).get<int>();
    };
    get_int("obs_dim", s.obs_dim);
    get_int("act_dim", s.act_dim);
    get_int("obs_horizon", s.obs_horizon);
    get_int("pred_horizon", s.pred_horizon);
    get_int("action_horizon", s.action_horizon);
    get_int("embed_dim", s.embed_dim);
    get_int("kernel", s.kernel);
    get_int("groups", s.groups);
    get_int("num_train_steps", s.num_train_steps);
    field = "down_dims";
    s.down_dims = j.at("down_dims").get<std::vector<int>>();
    field = "clip_sample";
    s.clip_sample = j.at("clip_sample").get<bool>();
    field = "variant";
    const auto variant = j.at("variant").get<std::string>();
    if (variant != "course" && variant != "diffusers")
      return make_error(ErrorCode::corrupt,
                        "diffusion architecture: variant '" + variant + "'; valid: course, diffusers");
    s.variant = variant == "course" ? DdpmVariant::course : DdpmVariant::diffusers;
    field = "beta_schedule";
    auto sched = parse_beta_schedule(j.at("beta_schedule").get<std::string>());
    if (!sched) return sched.error().with_context("diffusion architecture");
    s.schedule = *sched;
  } catch (const std::exception&) {
    return make_error(ErrorCode::corrupt, "diffusion architecture: field '" + field + "' missing or of the wrong type");
  }
  return s;
}

bool is_diffusion_checkpoint(const checkpoint::Checkpoint& ck) {
  const auto j = nlohmann::json::parse(ck.architecture, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("kind") && j["kind"].is_string() && j["kind"].get<std::string>() == "diffusion";
}

checkpoint::Checkpoint diffusion_to_checkpoint(const DiffusionPolicy& policy, std::span<const float> raw,
                                               const std::map<std::string, std::string>& metadata) {
  checkpoint::Checkpoint ck;
  const auto& ps = policy.params();
  core::check(raw.empty() || raw.size() == ps.slab_size(), "diffusion_to_checkpoint: raw weights must be a whole slab");
  for (const auto& info : ps.infos()) {
    std::vector<std::int64_t> shape(info.shape.begin(), info.shape.end());
    ck.parameters.push_back(NamedTensor::from_f32(info.name, shape, ps.values().subspan(info.offset, info.size)));
    if (!raw.empty())
      ck.parameters.push_back(NamedTensor::from_f32("raw." + info.name, shape, raw.subspan(info.offset, info.size)));
  }
  const auto& s = policy.spec();
  add_stats(ck, "state.min", s.obs_min);
  add_stats(ck, "state.max", s.obs_max);
  add_stats(ck, "action.min", s.act_min);
  add_stats(ck, "action.max", s.act_max);
  ck.architecture = diffusion_spec_to_json(s);
  ck.metadata = metadata;
  ck.metadata["algo"] = "diffusion";
  ck.metadata["policy"] = describe(s);
  return ck;
}

core::Expected<std::unique_ptr<DiffusionPolicy>> diffusion_from_checkpoint(const checkpoint::Checkpoint& ck) {
  auto spec = diffusion_spec_from_json(ck.architecture);
  if (!spec) return spec.error();
  DiffusionSpec& s = *spec;
  struct Stat {
    const char* name;
    std::vector<float>* out;
    int dim;
  };
  for (const Stat& st : {Stat{"state.min", &s.obs_min, s.obs_dim}, Stat{"state.max", &s.obs_max, s.obs_dim},
                         Stat{"action.min", &s.act_min, s.act_dim}, Stat{"action.max", &s.act_max, s.act_dim}}) {
    auto v = get_stats(ck, st.name, st.dim);
    if (!v) return v.error();
    *st.out = std::move(*v);
  }
  if (auto ok = validate(s); !ok) return ok.error().with_context("diffusion architecture");
  auto policy = std::make_unique<DiffusionPolicy>(s);
  auto& ps = policy->params();
  for (const auto& info : ps.infos()) {
    const auto* t = checkpoint::find_tensor(ck.parameters, info.name);
    if (t == nullptr) return make_error(ErrorCode::mismatch, "parameter '" + info.name + "' is missing");
    const std::vector<std::int64_t> want(info.shape.begin(), info.shape.end());
    if (t->dtype != checkpoint::DType::f32 || t->shape != want)
      return make_error(ErrorCode::mismatch, "parameter '" + info.name + "' has shape " +
                                                 checkpoint::shape_string(t->shape) + ", expected " +
                                                 checkpoint::shape_string(want));
    const auto f = t->f32();
    std::copy(f.begin(), f.end(), ps.values().begin() + static_cast<std::ptrdiff_t>(info.offset));
  }
  return policy;
}

}  // namespace mimic::policies
