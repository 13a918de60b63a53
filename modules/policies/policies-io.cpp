module;
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>
module mimic.policies;
import mimic.core;
import mimic.checkpoint;

namespace mimic::policies {

namespace {
using checkpoint::NamedTensor;

void add_norm(std::vector<NamedTensor>& out, const Normalizer& n, const std::string& prefix) {
  if (!n.active()) return;
  const auto dim = static_cast<std::int64_t>(n.mean.size());
  out.push_back(NamedTensor::from_f32(prefix + ".mean", {dim}, n.mean));
  out.push_back(NamedTensor::from_f32(prefix + ".std", {dim}, n.std));
}

core::Expected<void> read_norm(const checkpoint::Checkpoint& c, const std::string& prefix, bool expected, int dim,
                               Normalizer& out) {
  if (!expected) return {};
  const auto* mean = checkpoint::find_tensor(c.normalization, prefix + ".mean");
  const auto* sd = checkpoint::find_tensor(c.normalization, prefix + ".std");
  if (!mean || !sd || mean->dtype != checkpoint::DType::f32 || sd->dtype != checkpoint::DType::f32 ||
      mean->numel() != dim || sd->numel() != dim) {
    return core::make_error(core::ErrorCode::corrupt,
                            "normalisation tensors " + prefix + ".mean/.std missing or of the wrong size");
  }
  out.mean.assign(mean->f32().begin(), mean->f32().end());
  out.std.assign(sd->f32().begin(), sd->f32().end());
  return {};
}
}  // namespace

checkpoint::Checkpoint to_checkpoint(const Policy& policy, const std::map<std::string, std::string>& metadata) {
  if (policy.spec().kind == PolicyKind::diffusion) {
    // Only DiffusionActor carries this kind (make_policy refuses it).
    return diffusion_to_checkpoint(static_cast<const DiffusionActor&>(policy).diffusion(), {}, metadata);
  }
  checkpoint::Checkpoint c;
  const auto& ps = policy.params();
  for (const auto& info : ps.infos()) {
    std::vector<std::int64_t> shape(info.shape.begin(), info.shape.end());
    c.parameters.push_back(NamedTensor::from_f32(info.name, shape, ps.values().subspan(info.offset, info.size)));
  }
  add_norm(c.normalization, policy.spec().obs_norm, "obs");
  add_norm(c.normalization, policy.spec().act_norm, "action");
  c.architecture = spec_to_json(policy.spec());
  c.metadata = metadata;
  c.metadata["policy"] = describe(policy.spec());
  return c;
}

core::Expected<std::unique_ptr<Policy>> from_checkpoint(const checkpoint::Checkpoint& c) {
  if (is_diffusion_checkpoint(c)) {
    auto d = diffusion_from_checkpoint(c);
    if (!d) return d.error();
    return std::unique_ptr<Policy>(std::make_unique<DiffusionActor>(std::move(*d)));
  }
  auto spec = spec_from_json(c.architecture);
  if (!spec) return spec.error();
  const auto arch = normalization_flags(c.architecture);
  if (auto ok = read_norm(c, "obs", arch.first, spec->obs_dim, spec->obs_norm); !ok) return ok.error();
  if (auto ok = read_norm(c, "action", arch.second, spec->act_dim, spec->act_norm); !ok) return ok.error();
  auto made = make_policy(*spec);
  if (!made) return made.error().with_context("policy architecture");
  auto& policy = **made;
  auto& ps = policy.params();
  if (c.parameters.size() != ps.count()) {
    return core::make_error(core::ErrorCode::mismatch, "checkpoint has " + std::to_string(c.parameters.size()) +
                                                           " parameters, the architecture needs " +
                                                           std::to_string(ps.count()));
  }
  for (const auto& info : ps.infos()) {
    const auto* t = checkpoint::find_tensor(c.parameters, info.name);
    if (!t) return core::make_error(core::ErrorCode::mismatch, "parameter '" + info.name + "' is missing");
    std::vector<std::int64_t> want(info.shape.begin(), info.shape.end());
    if (t->dtype != checkpoint::DType::f32 || t->shape != want) {
      return core::make_error(core::ErrorCode::mismatch, "parameter '" + info.name + "' has shape " +
                                                             checkpoint::shape_string(t->shape) + ", expected " +
                                                             checkpoint::shape_string(want));
    }
    auto dst = ps.values().subspan(info.offset, info.size);
    const auto src = t->f32();
    std::copy(src.begin(), src.end(), dst.begin());
  }
  return std::move(*made);
}

core::Expected<void> save_policy(const std::string& path, const Policy& policy,
                                 const std::map<std::string, std::string>& metadata) {
  if (!policy.params().all_finite()) {
    return core::make_error(core::ErrorCode::numeric, "policy " + path + ": refusing to save non-finite weights");
  }
  return checkpoint::write_checkpoint(path, to_checkpoint(policy, metadata));
}

core::Expected<std::unique_ptr<Policy>> load_policy(const std::string& path) {
  auto c = checkpoint::read_checkpoint(path);
  if (!c) return c.error();
  auto p = from_checkpoint(*c);
  if (!p) return p.error().with_context("checkpoint " + path);
  return p;
}

}  // namespace mimic::policies
