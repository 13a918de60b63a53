module;
#include <cmath>
#include <span>
#include <string>
module mimic.nn;

import mimic.core;

namespace mimic::nn {

void init_uniform(std::span<float> values, float bound, core::Rng& rng) {
  for (float& v : values) v = static_cast<float>(rng.uniform(-static_cast<double>(bound), static_cast<double>(bound)));
}

void init_constant(std::span<float> values, float value) {
  for (float& v : values) v = value;
}

namespace {
void check_rank(const ParamSet& params, ParamId id, std::size_t rank, const char* op) {
  const ParamInfo& i = params.info(id);
  if (!(i.shape.size() == rank)) [[unlikely]]
    core::fail(std::string(op) + ": parameter '" + i.name + "' has rank " + std::to_string(i.shape.size()) +
               ", expected " + std::to_string(rank));
}
void check_bias(const ParamSet& params, ParamId bias, int n, const char* op) {
  const ParamInfo& i = params.info(bias);
  if (!(i.shape.size() == 1 && i.shape[0] == n)) [[unlikely]]
    core::fail(std::string(op) + ": bias '" + i.name + "' must have shape [" + std::to_string(n) + "]");
}
}  // namespace

void init_linear(ParamSet& params, ParamId weight, ParamId bias, core::Rng& rng) {
  check_rank(params, weight, 2, "init_linear");
  const auto& s = params.info(weight).shape;  // (out x in)
  check_bias(params, bias, s[0], "init_linear");
  const float bound = static_cast<float>(1.0 / std::sqrt(static_cast<double>(s[1])));
  init_uniform(params.values(weight), bound, rng);
  init_uniform(params.values(bias), bound, rng);
}

void init_conv1d(ParamSet& params, ParamId weight, ParamId bias, core::Rng& rng) {
  check_rank(params, weight, 3, "init_conv1d");
  const auto& s = params.info(weight).shape;  // (out x in x k)
  check_bias(params, bias, s[0], "init_conv1d");
  const float bound = static_cast<float>(1.0 / std::sqrt(static_cast<double>(s[1]) * s[2]));
  init_uniform(params.values(weight), bound, rng);
  init_uniform(params.values(bias), bound, rng);
}

void init_conv_transpose1d(ParamSet& params, ParamId weight, ParamId bias, core::Rng& rng) {
  check_rank(params, weight, 3, "init_conv_transpose1d");
  const auto& s = params.info(weight).shape;  // (in x out x k): PyTorch's fan_in is dim 1 times k
  check_bias(params, bias, s[1], "init_conv_transpose1d");
  const float bound = static_cast<float>(1.0 / std::sqrt(static_cast<double>(s[1]) * s[2]));
  init_uniform(params.values(weight), bound, rng);
  init_uniform(params.values(bias), bound, rng);
}

void init_group_norm(ParamSet& params, ParamId weight, ParamId bias) {
  init_constant(params.values(weight), 1.0f);
  init_constant(params.values(bias), 0.0f);
}

}  // namespace mimic::nn
