module;
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>
module mimic.policies;
import mimic.core;
import mimic.nn;

namespace mimic::policies {

core::Expected<void> validate(const UnetConfig& c) {
  auto bad = [](const std::string& what) {
    return core::make_error(core::ErrorCode::invalid_argument, "unet: " + what);
  };
  if (c.input_dim <= 0) return bad("input_dim must be positive");
  if (c.global_cond_dim < 0) return bad("global_cond_dim must be >= 0");
  if (c.embed_dim <= 2 || c.embed_dim % 2 != 0) return bad("embed_dim must be even and > 2");
  if (c.down_dims.size() < 2) return bad("down_dims needs at least 2 levels");
  if (c.kernel <= 0 || c.kernel % 2 == 0) return bad("kernel must be odd and positive");
  if (c.groups <= 0) return bad("groups must be positive");
  for (int d : c.down_dims)
    if (d <= 0 || d % c.groups != 0) return bad("every down_dims entry must be a positive multiple of groups");
  return {};
}

std::int64_t unet_param_count(const UnetConfig& c) {
  // Each term is written from docs/algorithms.md §6.3 directly: Conv1d(i, o, k) = o·i·k + o, Linear(i, o) = o·i + o,
  // GroupNorm(o) = 2o, ConvTranspose1d(i, o, k) = i·o·k + o.
  using I = std::int64_t;
  const I e = c.embed_dim, k = c.kernel, cond = e + c.global_cond_dim;
  auto conv = [](I i, I o, I kk) { return o * i * kk + o; };
  auto lin = [](I i, I o) { return o * i + o; };
  auto res = [&](I i, I o) {
    return conv(i, o, k) + 2 * o + conv(o, o, k) + 2 * o + lin(cond, 2 * o) + (i != o ? conv(i, o, 1) : 0);
  };
  I n = lin(e, 4 * e) + lin(4 * e, e);
  std::vector<I> dims = {c.input_dim};
  for (int d : c.down_dims) dims.push_back(d);
  const std::size_t levels = c.down_dims.size();
  for (std::size_t l = 0; l < levels; ++l) {
    n += res(dims[l], dims[l + 1]) + res(dims[l + 1], dims[l + 1]);
    if (l + 1 < levels) n += conv(dims[l + 1], dims[l + 1], 3);
  }
  n += 2 * res(dims[levels], dims[levels]);
  for (std::size_t l = levels - 1; l >= 1; --l) {  // (in, out) = (dims[l], dims[l+1]) reversed, skipping level 0
    const I in = dims[l], out = dims[l + 1];
    n += res(2 * out, in) + res(in, in) + (in * in * 4 + in);
  }
  const I d0 = c.down_dims[0];
  n += conv(d0, d0, k) + 2 * d0 + conv(d0, c.input_dim, 1);
  return n;
}

namespace {

LayerParams put_layer(nn::ParamSet& ps, const std::string& name, std::initializer_list<int> wshape, int bias_len,
                      int in, int out, int k) {
  const auto w = ps.add(name + ".weight", wshape);
  const auto b = ps.add(name + ".bias", {bias_len});
  return {ps.info(w).offset, ps.info(b).offset, in, out, k};
}

LayerParams put_conv(nn::ParamSet& ps, const std::string& name, int in, int out, int k) {
  return put_layer(ps, name, {out, in, k}, out, in, out, k);
}

LayerParams put_gn(nn::ParamSet& ps, const std::string& name, int c) { return put_layer(ps, name, {c}, c, c, c, 1); }

LayerParams put_linear(nn::ParamSet& ps, const std::string& name, int in, int out) {
  return put_layer(ps, name, {out, in}, out, in, out, 1);
}

// ConditionalResidualBlock1D's registration order: blocks, cond_encoder, residual_conv.
ResBlockParams put_res(nn::ParamSet& ps, const std::string& name, int in, int out, int cond, int k) {
  ResBlockParams r;
  r.conv1 = put_conv(ps, name + ".blocks.0.block.0", in, out, k);
  r.gn1 = put_gn(ps, name + ".blocks.0.block.1", out);
  r.conv2 = put_conv(ps, name + ".blocks.1.block.0", out, out, k);
  r.gn2 = put_gn(ps, name + ".blocks.1.block.1", out);
  r.film = put_linear(ps, name + ".cond_encoder.1", cond, 2 * out);
  if (in != out) r.res = put_conv(ps, name + ".residual_conv", in, out, 1);
  return r;
}

}  // namespace

ConditionalUnet1D::ConditionalUnet1D(const UnetConfig& config) {
  if (auto ok = validate(config); !ok) core::check(false, ok.error().message);
  layout_.config = config;
  const int e = config.embed_dim, k = config.kernel;
  const int cond = e + config.global_cond_dim;
  layout_.cond_dim = cond;
  std::vector<int> dims = {config.input_dim};
  for (int d : config.down_dims) dims.push_back(d);
  const int levels = static_cast<int>(config.down_dims.size());
  auto& ps = params_;
  // One allocation for the whole slab: the exact element count plus at most one alignment gap per
  // tensor (≤ 12 per residual block; embedding, resampling and final layers besides).
  const std::size_t tensors = 12u * static_cast<std::size_t>(2 + 2 * levels + 2 * (levels - 1)) + 4u +
                              4u * static_cast<std::size_t>(levels - 1) + 6u;
  ps.reserve(static_cast<std::size_t>(unet_param_count(config)) + tensors * (nn::kParamAlign - 1));
  // The reference registers mid_modules, diffusion_step_encoder, up_modules, down_modules and
  // final_conv in that order; the slab follows it so init draws in state_dict order.
  layout_.mid.push_back(put_res(ps, "mid_modules.0", dims[levels], dims[levels], cond, k));
  layout_.mid.push_back(put_res(ps, "mid_modules.1", dims[levels], dims[levels], cond, k));
  layout_.emb1 = put_linear(ps, "diffusion_step_encoder.1", e, 4 * e);
  layout_.emb2 = put_linear(ps, "diffusion_step_encoder.3", 4 * e, e);
  for (int l = levels - 1, u = 0; l >= 1; --l, ++u) {
    const int in = dims[l], out = dims[l + 1];
    const std::string name = "up_modules." + std::to_string(u);
    layout_.up.push_back(put_res(ps, name + ".0", 2 * out, in, cond, k));
    layout_.up.push_back(put_res(ps, name + ".1", in, in, cond, k));
    // ConvTranspose1d weight is (in, out, k) = (in, in, 4).
    layout_.upsample.push_back(put_layer(ps, name + ".2.conv", {in, in, 4}, in, in, in, 4));
  }
  for (int l = 0; l < levels; ++l) {
    const std::string name = "down_modules." + std::to_string(l);
    layout_.down.push_back(put_res(ps, name + ".0", dims[l], dims[l + 1], cond, k));
    layout_.down.push_back(put_res(ps, name + ".1", dims[l + 1], dims[l + 1], cond, k));
    if (l + 1 < levels) layout_.downsample.push_back(put_conv(ps, name + ".2.conv", dims[l + 1], dims[l + 1], 3));
  }
  const int d0 = config.down_dims[0];
  layout_.final_conv = put_conv(ps, "final_conv.0.block.0", d0, d0, k);
  layout_.final_gn = put_gn(ps, "final_conv.0.block.1", d0);
  layout_.final_out = put_conv(ps, "final_conv.1", d0, config.input_dim, 1);
}

void ConditionalUnet1D::init(core::Rng& rng) {
  // Every parameter pair (weight, bias) in slab order; the layer kind follows from its name.
  const auto infos = params_.infos();
  for (std::size_t i = 0; i + 1 < infos.size(); i += 2) {
    const nn::ParamId w{static_cast<std::uint32_t>(i)}, b{static_cast<std::uint32_t>(i + 1)};
    const auto& name = infos[i].name;
    const auto& shape = infos[i].shape;
    if (shape.size() == 1)
      nn::init_group_norm(params_, w, b);
    else if (shape.size() == 2)
      nn::init_linear(params_, w, b, rng);
    else if (name.find(".2.conv.") != std::string::npos && name.rfind("up_modules", 0) == 0)
      nn::init_conv_transpose1d(params_, w, b, rng);
    else
      nn::init_conv1d(params_, w, b, rng);
  }
}

}  // namespace mimic::policies
