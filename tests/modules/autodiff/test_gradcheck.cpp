// Central-difference gradient checks in float64, one table row per primitive and composite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>
import mimic.tensor;
import mimic.autodiff;

namespace {

namespace ad = mimic::autodiff;
using ad::Shape;
using ad::Trans;
using ad::Var;
using Tape = ad::TapeD;

// How an input's random values are drawn: kinks (relu at 0, clamp bounds) and singular points
// (log 0, division by 0) are kept well away from the ±h probes.
enum class Domain { any, positive, off_kink, inside_clamp };

struct Input {
  Shape shape;
  Domain domain = Domain::any;
};

using Build = std::function<Var(Tape&, const std::vector<Var>&)>;

struct GradCase {
  std::string name;
  std::vector<Input> inputs;
  Build build;
};

std::vector<double> draw(const Input& in, std::uint64_t seed) {
  std::vector<double> v(static_cast<std::size_t>(in.shape.numel()));
  std::uint64_t s = seed * 0x9E3779B97F4A7C15ull + 12345;
  for (auto& x : v) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const double u = double(s >> 11) / 9007199254740992.0;  // [0, 1)
    switch (in.domain) {
      case Domain::any:
        x = 4 * u - 2;
        break;
      case Domain::positive:
        x = 0.5 + 2 * u;
        break;
      case Domain::off_kink:
        x = (u < 0.5 ? -1 : 1) * (0.05 + 2 * u);
        break;
      case Domain::inside_clamp:
        x = (u < 0.5 ? -1 : 1) * (0.05 + 2 * u);
        break;  // bounds ±0.5 are avoided below
    }
    if (in.domain == Domain::inside_clamp && std::abs(std::abs(x) - 0.5) < 0.02) x += 0.05;
  }
  return v;
}

const std::int64_t kRows[] = {2, 0, 2, 1};  // gather_rows indices (a repeated row accumulates)
const std::int64_t kCols[] = {3, 0, 2};     // gather_last / categorical classes, one per row

const std::vector<GradCase>& cases() {
  static const std::vector<GradCase> table = {
      {"add_broadcast", {{Shape{3, 4}}, {Shape{4}}}, [](Tape& t, auto& v) { return t.add(v[0], v[1]); }},
      {"sub_broadcast_left", {{Shape{4}}, {Shape{3, 4}}}, [](Tape& t, auto& v) { return t.sub(v[0], v[1]); }},
      {"mul", {{Shape{3, 4}}, {Shape{3, 4}}}, [](Tape& t, auto& v) { return t.mul(v[0], v[1]); }},
      {"mul_broadcast", {{Shape{2, 3, 4}}, {Shape{3, 4}}}, [](Tape& t, auto& v) { return t.mul(v[0], v[1]); }},
      {"div_broadcast",
       {{Shape{3, 4}}, {Shape{4}, Domain::positive}},
       [](Tape& t, auto& v) { return t.div(v[0], v[1]); }},
      {"neg", {{Shape{5}}}, [](Tape& t, auto& v) { return t.neg(v[0]); }},
      {"exp", {{Shape{5}}}, [](Tape& t, auto& v) { return t.exp(v[0]); }},
      {"log", {{Shape{5}, Domain::positive}}, [](Tape& t, auto& v) { return t.log(v[0]); }},
      {"tanh", {{Shape{5}}}, [](Tape& t, auto& v) { return t.tanh(v[0]); }},
      {"relu", {{Shape{8}, Domain::off_kink}}, [](Tape& t, auto& v) { return t.relu(v[0]); }},
      {"sigmoid", {{Shape{5}}}, [](Tape& t, auto& v) { return t.sigmoid(v[0]); }},
      {"softplus", {{Shape{5}}}, [](Tape& t, auto& v) { return t.softplus(v[0]); }},
      {"mish", {{Shape{6}}}, [](Tape& t, auto& v) { return t.mish(v[0]); }},
      {"square", {{Shape{5}}}, [](Tape& t, auto& v) { return t.square(v[0]); }},
      {"clamp", {{Shape{8}, Domain::inside_clamp}}, [](Tape& t, auto& v) { return t.clamp(v[0], -0.5, 0.5); }},
      {"add_scalar", {{Shape{4}}}, [](Tape& t, auto& v) { return t.add_scalar(v[0], 1.5); }},
      {"mul_scalar", {{Shape{4}}}, [](Tape& t, auto& v) { return t.mul_scalar(v[0], -2.5); }},
      {"matmul_nn", {{Shape{3, 4}}, {Shape{4, 5}}}, [](Tape& t, auto& v) { return t.matmul(v[0], v[1]); }},
      {"matmul_nt",
       {{Shape{3, 4}}, {Shape{5, 4}}},
       [](Tape& t, auto& v) { return t.matmul(v[0], v[1], Trans::no, Trans::yes); }},
      {"matmul_tn",
       {{Shape{4, 3}}, {Shape{4, 5}}},
       [](Tape& t, auto& v) { return t.matmul(v[0], v[1], Trans::yes, Trans::no); }},
      {"matmul_tt",
       {{Shape{4, 3}}, {Shape{5, 4}}},
       [](Tape& t, auto& v) { return t.matmul(v[0], v[1], Trans::yes, Trans::yes); }},
      {"matmul_batched", {{Shape{2, 3, 4}}, {Shape{2, 4, 2}}}, [](Tape& t, auto& v) { return t.matmul(v[0], v[1]); }},
      {"matmul_batched_shared_t",
       {{Shape{2, 3, 4}}, {Shape{5, 4}}},
       [](Tape& t, auto& v) { return t.matmul(v[0], v[1], Trans::no, Trans::yes); }},
      {"linear",
       {{Shape{3, 4}}, {Shape{5, 4}}, {Shape{5}}},
       [](Tape& t, auto& v) { return t.linear(v[0], v[1], v[2]); }},
      {"linear_rank3_no_bias",
       {{Shape{2, 3, 4}}, {Shape{2, 4}}},
       [](Tape& t, auto& v) { return t.linear(v[0], v[1], Var{}); }},
      {"transpose", {{Shape{2, 3, 4}}}, [](Tape& t, auto& v) { return t.transpose(v[0]); }},
      {"reshape", {{Shape{2, 6}}}, [](Tape& t, auto& v) { return t.square(t.reshape(v[0], Shape{3, 4})); }},
      {"broadcast_leading", {{Shape{4}}}, [](Tape& t, auto& v) { return t.broadcast(v[0], Shape{3, 4}); }},
      {"broadcast_axis", {{Shape{3, 1, 4}}}, [](Tape& t, auto& v) { return t.broadcast(v[0], Shape{3, 2, 4}); }},
      {"sum_axis", {{Shape{3, 4, 2}}}, [](Tape& t, auto& v) { return t.sum(v[0], 1); }},
      {"mean_axis", {{Shape{3, 4}}}, [](Tape& t, auto& v) { return t.mean(v[0], 0); }},
      {"concat",
       {{Shape{2, 1, 3}}, {Shape{2, 2, 3}}, {Shape{2, 3, 3}}},
       [](Tape& t, auto& v) { return t.concat({v[0], v[1], v[2]}, 1); }},
      {"slice", {{Shape{3, 6}}}, [](Tape& t, auto& v) { return t.slice(v[0], 1, 2, 3); }},
      {"gather_rows", {{Shape{3, 2}}}, [](Tape& t, auto& v) { return t.gather_rows(v[0], kRows); }},
      {"gather_last", {{Shape{3, 4}}}, [](Tape& t, auto& v) { return t.gather_last(v[0], kCols); }},
      {"log_softmax", {{Shape{3, 4}}}, [](Tape& t, auto& v) { return t.log_softmax(v[0]); }},
      {"conv1d_k5_p2",
       {{Shape{2, 3, 6}}, {Shape{4, 3, 5}}, {Shape{4}}},
       [](Tape& t, auto& v) { return t.conv1d(v[0], v[1], v[2], 1, 2); }},
      {"conv1d_downsample_no_bias",
       {{Shape{2, 2, 7}}, {Shape{3, 2, 3}}},
       [](Tape& t, auto& v) { return t.conv1d(v[0], v[1], Var{}, 2, 1); }},
      {"conv_transpose1d_upsample",
       {{Shape{2, 3, 3}}, {Shape{3, 2, 4}}, {Shape{2}}},
       [](Tape& t, auto& v) { return t.conv_transpose1d(v[0], v[1], v[2], 2, 1); }},
      {"group_norm",
       {{Shape{2, 4, 3}}, {Shape{4}}, {Shape{4}}},
       [](Tape& t, auto& v) { return t.group_norm(v[0], 2, v[1], v[2]); }},
      {"group_norm_rank2_no_affine",
       {{Shape{3, 6}}},
       [](Tape& t, auto& v) { return t.group_norm(v[0], 3, Var{}, Var{}); }},
      {"sum_all", {{Shape{2, 3}}}, [](Tape& t, auto& v) { return t.sum_all(v[0]); }},
      {"mean_all", {{Shape{2, 3}}}, [](Tape& t, auto& v) { return t.mean_all(v[0]); }},
      {"mse", {{Shape{3, 2}}, {Shape{3, 2}}}, [](Tape& t, auto& v) { return t.mse(v[0], v[1]); }},
      {"gaussian_log_prob",
       {{Shape{3, 2}}, {Shape{3, 2}}, {Shape{3, 2}}},
       [](Tape& t, auto& v) { return t.gaussian_log_prob(v[0], v[1], v[2]); }},
      {"gaussian_log_prob_shared_log_std",
       {{Shape{3, 2}}, {Shape{3, 2}}, {Shape{2}}},
       [](Tape& t, auto& v) { return t.gaussian_log_prob(v[0], v[1], v[2]); }},
      {"categorical_log_prob", {{Shape{3, 4}}}, [](Tape& t, auto& v) { return t.categorical_log_prob(v[0], kCols); }},
  };
  return table;
}

class GradCheck : public ::testing::TestWithParam<std::size_t> {};

// loss = Σ out ⊙ R for fixed random R, so every output element's gradient matters.
double run(Tape& tape, const GradCase& c, std::vector<std::vector<double>>& values,
           std::vector<std::vector<double>>& grads, const std::vector<double>& weights, bool backward) {
  tape.rewind();
  std::vector<Var> vars;
  for (std::size_t i = 0; i < c.inputs.size(); ++i)
    vars.push_back(tape.param({values[i].data(), c.inputs[i].shape}, {grads[i].data(), c.inputs[i].shape}));
  const Var out = c.build(tape, vars);
  const Var r = tape.input({weights.data(), tape.shape(out)});
  const Var loss = tape.sum_all(tape.mul(out, r));
  if (backward) tape.backward(loss);
  return tape.item(loss);
}

TEST_P(GradCheck, CentralDifferencesMatch) {
  const GradCase& c = cases()[GetParam()];
  std::vector<std::vector<double>> values, grads;
  for (std::size_t i = 0; i < c.inputs.size(); ++i) {
    values.push_back(draw(c.inputs[i], 100 + i));
    grads.emplace_back(values.back().size(), 0.0);
  }
  Tape tape;
  // The output shape is only known after one build; draw R for it then.
  std::vector<double> weights(1024);
  {
    const Input w_spec{Shape{1024}};
    weights = draw(w_spec, 7);
  }
  run(tape, c, values, grads, weights, true);
  const double h = 1e-6;
  int checked = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < values[i].size(); ++j) {
      std::vector<std::vector<double>> scratch(grads.size());
      for (std::size_t q = 0; q < grads.size(); ++q) scratch[q].assign(grads[q].size(), 0.0);
      const double keep = values[i][j];
      values[i][j] = keep + h;
      const double up = run(tape, c, values, scratch, weights, false);
      values[i][j] = keep - h;
      const double down = run(tape, c, values, scratch, weights, false);
      values[i][j] = keep;
      const double fd = (up - down) / (2 * h);
      EXPECT_NEAR(grads[i][j], fd, 1e-6 * (1 + std::abs(fd))) << c.name << " input " << i << " element " << j;
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

INSTANTIATE_TEST_SUITE_P(AllOps, GradCheck, ::testing::Range<std::size_t>(0, cases().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& info) { return cases()[info.param].name; });

}  // namespace
