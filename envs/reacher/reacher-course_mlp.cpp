module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>
module mimic.envs.reacher;
import mimic.core;
import mimic.envs.api;
import :noise;

namespace mimic::envs::reacher {
namespace {

struct Layer {
  int in = 0, out = 0;
  std::vector<double> w;  // (out x in)
  std::vector<double> b;  // (out)
};

class CourseMlp final : public Expert {
 public:
  CourseMlp(Layer l0, Layer l1, Layer l2, double noise_std)
      : l0_(std::move(l0)), l1_(std::move(l1)), l2_(std::move(l2)), noise_std_(noise_std), h0_(l0_.out), h1_(l1_.out) {}

  void prepare(int n_envs, std::uint64_t seed) override { noise_.prepare(n_envs, seed); }

  void begin_episode(int, std::span<const double>) override {}

  void act(int i, std::span<const double> obs, std::span<double> action) override {
    core::check((obs.size() == 11 || obs.size() == 10) && action.size() == 2,
                "reacher-course-mlp: needs a 10- or 11-D observation and 2 actions");
    double o[11] = {};
    std::copy(obs.begin(), obs.end(), o);  // v5 obs: the missing z difference is 0
    dense(l0_, o, h0_.data(), true);
    dense(l1_, h0_.data(), h1_.data(), true);
    double mean[2];
    dense(l2_, h1_.data(), mean, false);
    for (int k = 0; k < 2; ++k) action[k] = std::tanh(mean[k]);
    noise_.add(i, noise_std_, action, "reacher-course-mlp");
  }

 private:
  static void dense(const Layer& l, const double* x, double* y, bool relu) {
    for (int r = 0; r < l.out; ++r) {
      double s = l.b[r];
      const double* w = &l.w[static_cast<std::size_t>(r) * l.in];
      for (int c = 0; c < l.in; ++c) s += w[c] * x[c];
      y[r] = relu ? std::max(0.0, s) : s;
    }
  }

  Layer l0_, l1_, l2_;
  double noise_std_;
  std::vector<double> h0_, h1_;  // (256) hidden activations, reused
  ActionNoise noise_;
};

core::Expected<Layer> load_layer(const std::vector<NpyArray>& arrays, const std::string& path,
                                 const std::string& prefix, int in, int out) {
  const NpyArray* w = find_array(arrays, prefix + "_weight");
  const NpyArray* b = find_array(arrays, prefix + "_bias");
  const auto bad = [&](const std::string& what) {
    return core::make_error(core::ErrorCode::mismatch, what).with_context("reacher-course-mlp weights " + path);
  };
  if (!w || !b) return bad("missing " + prefix + "_weight or " + prefix + "_bias");
  if (w->shape != std::vector<std::int64_t>{out, in})
    return bad(prefix + "_weight must be " + std::to_string(out) + "x" + std::to_string(in));
  if (b->shape != std::vector<std::int64_t>{out})
    return bad(prefix + "_bias must have " + std::to_string(out) + " values");
  Layer l;
  l.in = in;
  l.out = out;
  l.w = w->values;
  l.b = b->values;
  return l;
}

}  // namespace

core::Expected<std::unique_ptr<Expert>> make_reacher_course_mlp(const std::string& npz_path, double noise_std) {
  auto arrays = read_npz(npz_path);
  if (!arrays) return arrays.error();
  const NpyArray* w0 = find_array(*arrays, "fc0_weight");
  const int hidden = (w0 && w0->shape.size() == 2) ? static_cast<int>(w0->shape[0]) : 256;
  auto l0 = load_layer(*arrays, npz_path, "fc0", 11, hidden);
  if (!l0) return l0.error();
  auto l1 = load_layer(*arrays, npz_path, "fc1", hidden, hidden);
  if (!l1) return l1.error();
  auto l2 = load_layer(*arrays, npz_path, "mean", hidden, 2);
  if (!l2) return l2.error();
  return std::unique_ptr<Expert>(
      std::make_unique<CourseMlp>(std::move(*l0), std::move(*l1), std::move(*l2), noise_std));
}

}  // namespace mimic::envs::reacher
