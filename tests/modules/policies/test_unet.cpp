#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>
import mimic.core;
import mimic.nn;
import mimic.tensor;
import mimic.policies;

// ConditionalUnet1D: the reference parameter counts, a reference forward pass written here in the
// PyTorch (B, C, L) layout on the tensor module's conv1d / conv_transpose1d / group_norm kernels,
// and central-difference gradients of the channels-last graph in float64.
using namespace mimic;
using policies::ConditionalUnet1D;
using policies::UnetConfig;
using tensor::Shape;
using tensor::TensorD;

namespace {

UnetConfig config(int a, int g, int e, std::vector<int> dims, int groups = 8, int kernel = 5) {
  UnetConfig c;
  c.input_dim = a;
  c.global_cond_dim = g;
  c.embed_dim = e;
  c.down_dims = std::move(dims);
  c.groups = groups;
  c.kernel = kernel;
  return c;
}

struct Ref {  // the double reference network over a double copy of the slab
  const ConditionalUnet1D& net;
  std::vector<double> w;
  int groups;

  tensor::View<const double> param(const std::string& name) const {
    const auto id = net.params().find(name);
    EXPECT_TRUE(id.has_value()) << name;
    const auto& info = net.params().info(*id);
    Shape s;
    s.rank = static_cast<int>(info.shape.size());
    for (int i = 0; i < s.rank; ++i) s.dims[i] = info.shape[i];
    return {w.data() + info.offset, s};
  }
  static double mish(double x) { return x * std::tanh(std::log1p(std::exp(x))); }
  TensorD conv(const TensorD& x, const std::string& name, int stride, int pad) const {
    const auto wt = param(name + ".weight");
    const auto l = tensor::conv1d_out_length(x.size(2), wt.size(2), stride, pad);
    TensorD out(Shape{x.size(0), wt.size(0), l});
    tensor::conv1d_forward<double>(out.view(), x.view(), wt, param(name + ".bias"), stride, pad);
    return out;
  }
  TensorD block(const TensorD& x, const std::string& name) const {  // Conv1dBlock
    TensorD h = conv(x, name + ".0", 1, static_cast<int>(param(name + ".0.weight").size(2)) / 2);
    TensorD y(h.shape()), mean(Shape{h.size(0), groups}), rstd(Shape{h.size(0), groups});
    tensor::group_norm_forward<double>(y.view(), mean.view(), rstd.view(), h.view(), param(name + ".1.weight"),
                                       param(name + ".1.bias"), groups, 1e-5);
    for (auto& v : y.span()) v = mish(v);
    return y;
  }
  TensorD res(const TensorD& x, const std::string& name, const std::vector<double>& cond) const {
    TensorD h = block(x, name + ".blocks.0.block");
    const auto fw = param(name + ".cond_encoder.1.weight");
    const auto fb = param(name + ".cond_encoder.1.bias");
    const auto B = x.size(0), C = h.size(1), L = h.size(2), cd = fw.size(1);
    for (std::int64_t b = 0; b < B; ++b)
      for (std::int64_t c = 0; c < C; ++c) {
        double sc = fb[c], bi = fb[C + c];
        for (std::int64_t j = 0; j < cd; ++j) {
          const double m = mish(cond[b * cd + j]);
          sc += fw[c * cd + j] * m;
          bi += fw[(C + c) * cd + j] * m;
        }
        for (std::int64_t t = 0; t < L; ++t) h[(b * C + c) * L + t] = sc * h[(b * C + c) * L + t] + bi;
      }
    TensorD out = block(h, name + ".blocks.1.block");
    TensorD r = net.params().find(name + ".residual_conv.weight") ? conv(x, name + ".residual_conv", 1, 0) : x;
    for (std::int64_t i = 0; i < out.numel(); ++i) out[i] += r[i];
    return out;
  }
  std::vector<double> forward(const std::vector<double>& x_blc, std::span<const std::int32_t> t,
                              const std::vector<double>& gcond, int B, int H) const {
    const auto& c = net.config();
    const int A = c.input_dim, E = c.embed_dim, half = E / 2, G = c.global_cond_dim;
    std::vector<double> emb(static_cast<std::size_t>(B) * E);
    for (int b = 0; b < B; ++b)
      for (int i = 0; i < half; ++i) {
        const double f = std::exp(-std::log(10000.0) / (half - 1) * i);
        emb[b * E + i] = std::sin(t[b] * f);
        emb[b * E + half + i] = std::cos(t[b] * f);
      }
    auto linear = [&](const std::vector<double>& in, const std::string& name) {
      const auto wt = param(name + ".weight");
      const auto bs = param(name + ".bias");
      const auto o = wt.size(0), n = wt.size(1);
      std::vector<double> out(static_cast<std::size_t>(B * o));
      for (int b = 0; b < B; ++b)
        for (std::int64_t r = 0; r < o; ++r) {
          double s = bs[r];
          for (std::int64_t j = 0; j < n; ++j) s += wt[r * n + j] * in[b * n + j];
          out[b * o + r] = s;
        }
      return out;
    };
    auto e1 = linear(emb, "diffusion_step_encoder.1");
    for (auto& v : e1) v = mish(v);
    const auto e2 = linear(e1, "diffusion_step_encoder.3");
    std::vector<double> cond;
    for (int b = 0; b < B; ++b) {
      for (int i = 0; i < E; ++i) cond.push_back(e2[b * E + i]);
      for (int i = 0; i < G; ++i) cond.push_back(gcond[b * G + i]);
    }
    TensorD x(Shape{B, A, H});
    for (int b = 0; b < B; ++b)
      for (int t2 = 0; t2 < H; ++t2)
        for (int a = 0; a < A; ++a) x[(b * A + a) * H + t2] = x_blc[(b * H + t2) * A + a];
    const int levels = static_cast<int>(c.down_dims.size());
    std::vector<TensorD> skips;
    for (int l = 0; l < levels; ++l) {
      const std::string n = "down_modules." + std::to_string(l);
      x = res(x, n + ".0", cond);
      x = res(x, n + ".1", cond);
      skips.push_back(x);
      if (l + 1 < levels) x = conv(x, n + ".2.conv", 2, 1);
    }
    x = res(x, "mid_modules.0", cond);
    x = res(x, "mid_modules.1", cond);
    for (int u = 0; u + 1 < levels; ++u) {
      const std::string n = "up_modules." + std::to_string(u);
      const TensorD& s = skips[static_cast<std::size_t>(levels - 1 - u)];
      TensorD cat(Shape{B, x.size(1) + s.size(1), x.size(2)});
      const tensor::View<const double> parts[] = {x.view(), s.view()};
      tensor::concat<double>(cat.view(), parts, 1);
      x = res(cat, n + ".0", cond);
      x = res(x, n + ".1", cond);
      const auto wt = param(n + ".2.conv.weight");
      TensorD up(Shape{B, wt.size(1), tensor::conv_transpose1d_out_length(x.size(2), 4, 2, 1)});
      tensor::conv_transpose1d_forward<double>(up.view(), x.view(), wt, param(n + ".2.conv.bias"), 2, 1);
      x = up;
    }
    x = block(x, "final_conv.0.block");
    x = conv(x, "final_conv.1", 1, 0);
    std::vector<double> out(static_cast<std::size_t>(B) * H * A);
    for (int b = 0; b < B; ++b)
      for (int t2 = 0; t2 < H; ++t2)
        for (int a = 0; a < A; ++a) out[(b * H + t2) * A + a] = x[(b * A + a) * H + t2];
    return out;
  }
};

std::vector<double> randn(std::size_t n, std::uint64_t seed, double scale = 1.0) {
  core::Rng rng(seed);
  std::vector<double> v(n);
  for (auto& x : v) x = scale * rng.normal();
  return v;
}

}  // namespace

TEST(Unet, ReferenceParameterCounts) {
  const auto course = config(2, 16, 256, {256, 512, 1024});
  const auto maniskill = config(4, 70, 64, {64, 128, 256});
  EXPECT_EQ(policies::unet_param_count(course), 65439234);
  EXPECT_EQ(policies::unet_param_count(maniskill), 4339972);
  EXPECT_EQ(ConditionalUnet1D(maniskill).params().num_elements(), 4339972u);
  // Building the course network's 65M-parameter ParamSet is covered by CourseNetworkBuilds below.
  // The benchmark network (act 2, obs 2 × 11).
  const auto bench = config(2, 22, 64, {64, 128, 256});
  EXPECT_EQ(ConditionalUnet1D(bench).params().num_elements(),
            static_cast<std::size_t>(policies::unet_param_count(bench)));
}

// The course's network (docs/algorithms.md §6.3: [256, 512, 1024], embedding 256): 65,439,234 parameters,
// built in one slab allocation (ParamSet::reserve; the slab used to be reallocated on every add,
// which took two minutes here). The formula count must agree as well.
TEST(Unet, CourseNetworkBuilds) {
  const auto course = config(2, 16, 256, {256, 512, 1024});
  ConditionalUnet1D net(course);
  EXPECT_EQ(net.params().num_elements(), 65439234u);
  EXPECT_EQ(policies::unet_param_count(course), 65439234);
  EXPECT_LE(net.params().slab_size(), net.params().capacity());
  // The constructor's reservation sufficed: a growth would have doubled the capacity.
  EXPECT_LT(net.params().capacity(), net.params().slab_size() + 16 * 1024);
}

TEST(Unet, StateDictNamesAndShapes) {
  ConditionalUnet1D net(config(2, 8, 64, {64, 128, 256}));
  const auto& ps = net.params();
  auto shape = [&](const char* name) {
    const auto id = ps.find(name);
    EXPECT_TRUE(id.has_value()) << name;
    return id ? ps.info(*id).shape : std::vector<int>{};
  };
  EXPECT_EQ(shape("diffusion_step_encoder.1.weight"), (std::vector<int>{256, 64}));
  EXPECT_EQ(shape("down_modules.0.0.blocks.0.block.0.weight"), (std::vector<int>{64, 2, 5}));
  EXPECT_EQ(shape("down_modules.0.0.residual_conv.weight"), (std::vector<int>{64, 2, 1}));
  EXPECT_EQ(shape("down_modules.0.0.cond_encoder.1.weight"), (std::vector<int>{128, 72}));
  EXPECT_EQ(shape("down_modules.1.2.conv.weight"), (std::vector<int>{128, 128, 3}));
  EXPECT_FALSE(ps.find("down_modules.2.2.conv.weight").has_value());  // the last level does not downsample
  EXPECT_EQ(shape("up_modules.0.0.blocks.0.block.0.weight"), (std::vector<int>{128, 512, 5}));
  EXPECT_EQ(shape("up_modules.1.2.conv.weight"), (std::vector<int>{64, 64, 4}));
  EXPECT_EQ(shape("final_conv.1.weight"), (std::vector<int>{2, 64, 1}));
  EXPECT_EQ(ps.infos().front().name, "mid_modules.0.blocks.0.block.0.weight");
}

TEST(Unet, ForwardMatchesTheNclReference) {
  for (const auto& cfg : {config(2, 6, 16, {8, 16, 16}, 4, 5), config(3, 5, 8, {8, 8}, 2, 3)}) {
    ConditionalUnet1D net(cfg);
    core::Rng rng(3);
    net.init(rng);
    const int B = 3, H = 8;
    const auto vals = net.params().values();
    Ref ref{net, std::vector<double>(vals.begin(), vals.end()), cfg.groups};
    const auto x = randn(static_cast<std::size_t>(B) * H * cfg.input_dim, 4);
    const auto g = randn(static_cast<std::size_t>(B) * cfg.global_cond_dim, 5);
    const std::vector<std::int32_t> t = {0, 17, 99};
    const auto want = ref.forward(x, t, g, B, H);

    policies::UnetGraphT<double> gd(net.layout());
    gd.reserve(B, H);
    std::vector<double> out(want.size());
    gd.forward(ref.w.data(), x.data(), t, g.data(), B, out.data());
    // The step embedding is computed in float32 as in PyTorch, so the double graph agrees to ~1e-7.
    for (std::size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(out[i], want[i], 1e-7 * (1 + std::fabs(want[i]))) << i;

    policies::UnetGraph gf(net.layout());
    gf.reserve(B, H);
    std::vector<float> xf(x.begin(), x.end()), gf_in(g.begin(), g.end()), of(want.size());
    gf.forward(vals.data(), xf.data(), t, gf_in.data(), B, of.data());
    for (std::size_t i = 0; i < of.size(); ++i) EXPECT_NEAR(of[i], want[i], 2e-5 * (1 + std::fabs(want[i]))) << i;
  }
}

TEST(Unet, RowsDoNotDependOnTheBatch) {
  ConditionalUnet1D net(config(2, 4, 16, {8, 16}, 4, 5));
  core::Rng rng(8);
  net.init(rng);
  const int B = 4, H = 8;
  std::vector<float> x(B * H * 2), g(B * 4), out(B * H * 2), one(H * 2);
  core::Rng r2(9);
  r2.fill_normal(x);
  r2.fill_normal(g);
  const std::vector<std::int32_t> t = {3, 50, 99, 0};
  policies::UnetGraph graph(net.layout());
  graph.reserve(B, H);
  graph.forward(net.params().values().data(), x.data(), t, g.data(), B, out.data());
  for (int b = 0; b < B; ++b) {
    graph.forward(net.params().values().data(), x.data() + b * H * 2, std::span(t).subspan(b, 1), g.data() + b * 4, 1,
                  one.data());
    for (int i = 0; i < H * 2; ++i) EXPECT_NEAR(one[i], out[b * H * 2 + i], 1e-5);
  }
}

TEST(Unet, GradientsMatchCentralDifferencesInFloat64) {
  for (const auto& cfg : {config(2, 3, 8, {4, 8, 8}, 2, 3), config(2, 3, 8, {4, 8}, 2, 5)}) {
    ConditionalUnet1D net(cfg);
    core::Rng rng(11);
    net.init(rng);
    const auto vals = net.params().values();
    std::vector<double> w(vals.begin(), vals.end());
    // Larger weights make the GroupNorm/Mish nonlinearities matter.
    for (auto& v : w) v *= 1.5;
    const int B = 2, H = 8, A = cfg.input_dim;
    const auto x = randn(static_cast<std::size_t>(B) * H * A, 12);
    const auto g = randn(static_cast<std::size_t>(B) * cfg.global_cond_dim, 13);
    const auto r = randn(static_cast<std::size_t>(B) * H * A, 14);  // loss = Σ r·out
    const std::vector<std::int32_t> t = {5, 80};
    policies::UnetGraphT<double> graph(net.layout());
    graph.reserve(B, H);
    std::vector<double> out(r.size()), grad(w.size(), 0.0), dx(x.size());
    auto loss = [&](const std::vector<double>& ww, const std::vector<double>& xx) {
      graph.forward(ww.data(), xx.data(), t, g.data(), B, out.data());
      double s = 0;
      for (std::size_t i = 0; i < out.size(); ++i) s += r[i] * out[i];
      return s;
    };
    loss(w, x);
    graph.backward(w.data(), grad.data(), r.data(), dx.data());
    const double h = 1e-6;
    int checked = 0;
    for (const auto& info : net.params().infos()) {
      // A few entries of every parameter (first, middle, last).
      for (std::size_t j : {std::size_t{0}, info.size / 2, info.size - 1}) {
        const std::size_t i = info.offset + j;
        auto wp = w, wm = w;
        wp[i] += h;
        wm[i] -= h;
        const double fd = (loss(wp, x) - loss(wm, x)) / (2 * h);
        EXPECT_NEAR(grad[i], fd, 1e-6 * (1 + std::fabs(fd))) << info.name << "[" << j << "]";
        ++checked;
      }
    }
    for (std::size_t i = 0; i < x.size(); ++i) {
      auto xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const double fd = (loss(w, xp) - loss(w, xm)) / (2 * h);
      EXPECT_NEAR(dx[i], fd, 1e-6 * (1 + std::fabs(fd))) << "dx[" << i << "]";
    }
    EXPECT_GT(checked, 100);
  }
}

TEST(Unet, InferencePassMatchesTheTrainingGraph) {
  for (const auto& cfg :
       {config(2, 22, 64, {64, 128, 256}), config(3, 5, 16, {8, 16}, 4, 3), config(2, 6, 8, {8, 8, 16}, 2, 5)}) {
    ConditionalUnet1D net(cfg);
    core::Rng rng(21);
    net.init(rng);
    for (int B : {1, 5}) {
      const int H = 16;
      std::vector<float> x(static_cast<std::size_t>(B) * H * cfg.input_dim),
          g(static_cast<std::size_t>(B) * cfg.global_cond_dim);
      rng.fill_normal(x);
      rng.fill_normal(g);
      std::vector<std::int32_t> t;
      for (int b = 0; b < B; ++b) t.push_back(static_cast<std::int32_t>(rng.below(100)));
      std::vector<float> want(x.size()), got(x.size());
      policies::UnetGraph graph(net.layout());
      graph.reserve(B, H);
      graph.forward(net.params().values().data(), x.data(), t, g.data(), B, want.data());
      policies::UnetInfer infer(net.layout());
      infer.prepare(net.params().values().data());
      infer.reserve(B, H);
      infer.forward(x.data(), t, g.data(), B, got.data());
      for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-4 * (1 + std::fabs(want[i]))) << i;
    }
  }
}

TEST(Unet, Bf16WeightsStayCloseToFloat32) {
  // The ManiSkill-size network with PyTorch-initialised weights: bf16 weights (8 significant bits)
  // must keep the noise prediction within 1 % RMS of the float32 one.
  ConditionalUnet1D net(config(2, 22, 64, {64, 128, 256}));
  core::Rng rng(31);
  net.init(rng);
  const int B = 8, H = 16;
  std::vector<float> x(static_cast<std::size_t>(B) * H * 2), g(static_cast<std::size_t>(B) * 22);
  rng.fill_normal(x);
  rng.fill_normal(g);
  const std::vector<std::int32_t> t = {0, 10, 30, 50, 70, 90, 99, 5};
  std::vector<float> f32(x.size()), b16(x.size());
  policies::UnetInfer a(net.layout()), b(net.layout());
  a.prepare(net.params().values().data());
  b.prepare(net.params().values().data(), true);
  a.reserve(B, H);
  b.reserve(B, H);
  a.forward(x.data(), t, g.data(), B, f32.data());
  b.forward(x.data(), t, g.data(), B, b16.data());
  double num = 0, den = 0;
  for (std::size_t i = 0; i < f32.size(); ++i) {
    num += (f32[i] - b16[i]) * (f32[i] - b16[i]);
    den += f32[i] * f32[i];
  }
  const double rel = std::sqrt(num / den);
  EXPECT_LT(rel, 1e-2);
  EXPECT_GT(rel, 0.0);  // the bf16 path really ran
}
