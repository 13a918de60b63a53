#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>
import mimic.core;
import mimic.nn;

using mimic::nn::ParamSet;

TEST(ParamSet, NamedViewsShareOneAlignedSlab) {
  ParamSet ps;
  const auto w = ps.add("trunk.0.weight", {3, 5});
  const auto b = ps.add("trunk.0.bias", {3});
  const auto w2 = ps.add("trunk.2.weight", {2, 3});
  EXPECT_EQ(ps.count(), 3u);
  EXPECT_EQ(ps.num_elements(), 15u + 3u + 6u);
  EXPECT_EQ(ps.info(w).shape, (std::vector<int>{3, 5}));
  for (const auto& info : ps.infos()) EXPECT_EQ(info.offset % mimic::nn::kParamAlign, 0u) << info.name;
  // Views are windows into the slab, in insertion order, without overlap.
  EXPECT_EQ(ps.values(w).data(), ps.values().data() + ps.info(w).offset);
  EXPECT_GE(ps.info(b).offset, ps.info(w).offset + 15);
  EXPECT_GE(ps.info(w2).offset, ps.info(b).offset + 3);
  EXPECT_LE(ps.info(w2).offset + 6, ps.slab_size());
  EXPECT_EQ(ps.grads(b).data(), ps.grads().data() + ps.info(b).offset);
  ASSERT_TRUE(ps.find("trunk.2.weight").has_value());
  EXPECT_EQ(ps.find("trunk.2.weight")->index, w2.index);
  EXPECT_FALSE(ps.find("trunk.4.weight").has_value());
}

TEST(ParamSet, AddKeepsEarlierValuesAndZeroesNewOnes) {
  ParamSet ps;
  const auto a = ps.add("a", {4});
  for (int i = 0; i < 4; ++i) ps.values(a)[i] = float(i + 1);
  const auto c = ps.add("c", {7});
  for (int i = 0; i < 4; ++i) EXPECT_EQ(ps.values(a)[i], float(i + 1));
  for (float x : ps.values(c)) EXPECT_EQ(x, 0.0f);
  for (float x : ps.grads()) EXPECT_EQ(x, 0.0f);
}

TEST(ParamSet, CopyIsDeepAndHashFollowsValues) {
  ParamSet ps;
  const auto a = ps.add("a", {2, 2});
  ps.values(a)[3] = 1.5f;
  ParamSet copy = ps;
  EXPECT_EQ(copy.hash(), ps.hash());
  copy.values(a)[3] = 2.5f;
  EXPECT_EQ(ps.values(a)[3], 1.5f);
  EXPECT_NE(copy.hash(), ps.hash());
  copy.copy_values_from(ps);
  EXPECT_EQ(copy.hash(), ps.hash());
  // -0.0 and 0.0 hash differently (bitwise determinism).
  ParamSet z = ps;
  z.values(a)[0] = -0.0f;
  EXPECT_NE(z.hash(), ps.hash());
}

TEST(ParamSet, ZeroGradAndFiniteness) {
  ParamSet ps;
  const auto a = ps.add("a", {5});
  ps.grads(a)[2] = 3.0f;
  ps.zero_grad();
  EXPECT_EQ(ps.grads(a)[2], 0.0f);
  EXPECT_TRUE(ps.all_finite());
  ps.values(a)[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(ps.all_finite());
  ps.values(a)[4] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(ps.all_finite());
}

TEST(ParamSetDeath, MisuseNamesTheProblem) {
  ParamSet ps;
  ps.add("a", {2});
  EXPECT_DEATH(ps.add("a", {3}), "duplicate parameter name 'a'");
  EXPECT_DEATH(ps.add("b", {2, 0}), "non-positive dimension in shape \\[2, 0\\]");
  ParamSet other;
  other.add("a", {3});
  EXPECT_DEATH(ps.copy_values_from(other), "'a' \\[2\\] vs 'a' \\[3\\]");
}

TEST(Init, LinearMatchesPyTorchBoundsAndMoments) {
  ParamSet ps;
  const auto l = mimic::nn::add_linear(ps, "fc", 64, 300);
  mimic::core::Rng rng(3);
  mimic::nn::init_linear(ps, l.weight, l.bias, rng);
  const double bound = 1.0 / std::sqrt(64.0);
  double sum = 0, sq = 0;
  for (float x : ps.values(l.weight)) {
    ASSERT_LE(std::abs(x), bound);
    sum += x;
    sq += double(x) * x;
  }
  const double n = 64.0 * 300.0;
  EXPECT_NEAR(sum / n, 0.0, 4 * bound / std::sqrt(3.0 * n));
  EXPECT_NEAR(sq / n, bound * bound / 3.0, 0.05 * bound * bound / 3.0);  // variance of U(-b, b)
  for (float x : ps.values(l.bias)) ASSERT_LE(std::abs(x), bound);
}

TEST(Init, ConvBoundsUseTheRightFanIn) {
  ParamSet ps;
  const auto w = ps.add("conv.weight", {8, 3, 5});  // (out, in, k)
  const auto b = ps.add("conv.bias", {8});
  const auto tw = ps.add("up.weight", {6, 4, 4});  // (in, out, k): fan_in = out·k = 16
  const auto tb = ps.add("up.bias", {4});
  const auto gw = ps.add("gn.weight", {8});
  const auto gb = ps.add("gn.bias", {8});
  mimic::core::Rng rng(5);
  mimic::nn::init_conv1d(ps, w, b, rng);
  mimic::nn::init_conv_transpose1d(ps, tw, tb, rng);
  mimic::nn::init_group_norm(ps, gw, gb);
  float mx = 0, tmx = 0;
  for (float x : ps.values(w)) mx = std::max(mx, std::abs(x));
  for (float x : ps.values(tw)) tmx = std::max(tmx, std::abs(x));
  EXPECT_LE(mx, 1.0 / std::sqrt(15.0));
  EXPECT_GT(mx, 0.8 / std::sqrt(15.0));  // 120 draws reach close to the bound
  EXPECT_LE(tmx, 1.0 / std::sqrt(16.0));
  EXPECT_GT(tmx, 0.8 / std::sqrt(16.0));
  for (float x : ps.values(gw)) EXPECT_EQ(x, 1.0f);
  for (float x : ps.values(gb)) EXPECT_EQ(x, 0.0f);
}

TEST(Mlp, NamesAndParameterCountsMatchTheReferenceTable) {
  // docs/algorithms.md §1.1: 579 PolicyGaussian Reacher mlp(11, 128, 4, 2) has 18,564 parameters.
  ParamSet ps;
  const auto m = mimic::nn::add_mlp(ps, "trunk", {.in = 11, .hidden = 128, .out = 4, .depth = 2});
  EXPECT_EQ(ps.num_elements(), 18564u);
  ASSERT_EQ(m.layers.size(), 3u);
  const char* names[] = {"trunk.0.weight", "trunk.0.bias",   "trunk.2.weight",
                         "trunk.2.bias",   "trunk.4.weight", "trunk.4.bias"};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(ps.infos()[i].name, names[i]);
  EXPECT_EQ(ps.info(m.layers[2].weight).shape, (std::vector<int>{4, 128}));
  // 571 DAgger mlp(11, 1000, 2, 3): 2,016,002; depth 0 is one Linear.
  ParamSet big;
  mimic::nn::add_mlp(big, "trunk", {.in = 11, .hidden = 1000, .out = 2, .depth = 3});
  EXPECT_EQ(big.num_elements(), 2016002u);
  ParamSet lin;
  const auto l = mimic::nn::add_mlp(lin, "trunk", {.in = 4, .hidden = 0, .out = 1, .depth = 0});
  EXPECT_EQ(l.layers.size(), 1u);
  EXPECT_EQ(lin.infos()[0].name, "trunk.0.weight");
}

TEST(ParamSet, MoveKeepsViewsAndEmptiesTheSource) {
  ParamSet ps;
  const auto a = ps.add("a", {3});
  ps.values(a)[1] = 4.0f;
  const float* data = ps.values().data();
  ParamSet moved = std::move(ps);
  EXPECT_EQ(moved.values().data(), data);
  EXPECT_EQ(moved.values(a)[1], 4.0f);
  EXPECT_EQ(ps.count(), 0u);  // NOLINT(bugprone-use-after-move): the moved-from state is specified
  EXPECT_EQ(ps.slab_size(), 0u);
}

TEST(ParamSet, GrowthIsGeometricSoBuildingCopiesLinearly) {
  // Many small adds: the slab moves only O(log n) times (each move is counted where the data
  // pointer changes), and every earlier value and gradient survives each move.
  ParamSet ps;
  int moves = 0;
  const float* last = nullptr;
  std::vector<mimic::nn::ParamId> ids;
  for (int i = 0; i < 2000; ++i) {
    ids.push_back(ps.add("p" + std::to_string(i), {3, 7}));
    ps.values(ids.back())[0] = float(i);
    ps.grads(ids.back())[20] = float(-i);
    if (ps.values().data() != last) ++moves;
    last = ps.values().data();
    EXPECT_GE(ps.capacity(), ps.slab_size());
  }
  EXPECT_LE(moves, 16);  // 2000 adds of 32 floats: ~12 doublings, not 2000 reallocations
  for (int i = 0; i < 2000; ++i) {
    EXPECT_EQ(ps.values(ids[i])[0], float(i));
    EXPECT_EQ(ps.grads(ids[i])[20], float(-i));
    EXPECT_EQ(ps.values(ids[i])[1], 0.0f);
  }
  // Alignment gaps stay zero in both slabs.
  const auto infos = ps.infos();
  for (std::size_t k = 0; k + 1 < infos.size(); ++k)
    for (std::size_t j = infos[k].offset + infos[k].size; j < infos[k + 1].offset; ++j) {
      EXPECT_EQ(ps.values()[j], 0.0f);
      EXPECT_EQ(ps.grads()[j], 0.0f);
    }
}

TEST(ParamSet, ReserveKeepsTheSlabInPlace) {
  ParamSet ps;
  ps.add("first", {5});
  ps.values()[0] = 3.0f;
  ps.reserve(10'000);
  EXPECT_EQ(ps.capacity(), 10'000u);
  EXPECT_EQ(ps.values()[0], 3.0f);
  const float* slab = ps.values().data();
  // Views taken now stay valid across adds that fit the reservation.
  const auto view = ps.values(*ps.find("first"));
  for (int i = 0; i < 50; ++i) ps.add("w" + std::to_string(i), {10, 10});
  EXPECT_EQ(ps.values().data(), slab);
  EXPECT_EQ(view.data(), ps.values(*ps.find("first")).data());
  EXPECT_EQ(view[0], 3.0f);
  ps.reserve(10);  // never shrinks
  EXPECT_EQ(ps.capacity(), 10'000u);
  // A copy holds exactly the used slab; moving hands over the capacity.
  ParamSet copy(ps);
  EXPECT_EQ(copy.slab_size(), ps.slab_size());
  EXPECT_EQ(copy.hash(), ps.hash());
  ParamSet moved(std::move(ps));
  EXPECT_EQ(moved.capacity(), 10'000u);
  EXPECT_EQ(moved.values().data(), slab);
}
