#include <gtest/gtest.h>

#include "render_fixture.h"

#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.envs.render;

namespace envs = mimic::envs;
namespace reg = mimic::envs::registry;
namespace render = mimic::envs::render;

namespace {

envs::EnvData state(const envs::EnvSpec& spec, std::vector<double> qpos, std::vector<double> aux = {}) {
  envs::EnvData d;
  d.n_envs = 1;
  d.qpos = std::move(qpos);
  d.qvel.assign(static_cast<std::size_t>(spec.nv), 0.0);
  d.aux = aux.empty() ? std::vector<double>(static_cast<std::size_t>(spec.aux_dim), 0.0) : std::move(aux);
  d.distance = {0.0};
  return d;
}

envs::EnvSpec spec_of(const std::string& name, int nq, int aux_dim = 0) {
  envs::EnvSpec s;
  s.name = name;
  s.nq = s.nv = nq;
  s.aux_dim = aux_dim;
  return s;
}

// Pixel (x, y) of the image, as {r, g, b}.
std::vector<int> pixel(const render::Image& im, int x, int y) {
  const std::size_t k = (static_cast<std::size_t>(y) * im.width + x) * 3;
  return {im.rgb[k], im.rgb[k + 1], im.rgb[k + 2]};
}

// Image coordinates of world point (wx, wy) under the renderer's documented fit: view
// rectangle centred below a 26-px text band, aspect kept.
std::pair<int, int> to_pixel(double wx, double wy, double x0, double x1, double y0, double y1, int w, int h) {
  const double band = 26, s = std::min(w / (x1 - x0), (h - band) / (y1 - y0));
  return {static_cast<int>(std::lround(w / 2.0 + s * (wx - (x0 + x1) / 2))),
          static_cast<int>(std::lround(band + (h - band) / 2.0 - s * (wy - (y0 + y1) / 2)))};
}

bool reddish(const std::vector<int>& p) { return p[0] > 180 && p[1] < 110 && p[2] < 110; }
bool bluish(const std::vector<int>& p) { return p[2] > 120 && p[0] < 80; }

std::string out_dir() {
  const auto dir = std::filesystem::path(MIMIC_BINARY_DIR) / "test_scratch" / ("render_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace

reg::EnvInfo info_of(const std::string& name) {
  auto info = reg::env_info(name);
  EXPECT_TRUE(info.has_value()) << name;
  return info ? *info : reg::EnvInfo{};
}

// A scene of this test's own: a disc at (qpos[0], qpos[1]) on a 2 x 2 world, as an env folder
// would register it. The renderer has no code for it.
class DotScene final : public reg::Scene {
 public:
  [[nodiscard]] mimic::core::Expected<void> check(const envs::EnvSpec&) const override { return {}; }
  [[nodiscard]] reg::View view() const override { return {-1, 1, -1, 1}; }
  void draw(reg::Canvas& c, const envs::EnvSpec&, const envs::EnvData& d, int i, int) override {
    c.disc(d.qpos[static_cast<std::size_t>(2 * i)], d.qpos[static_cast<std::size_t>(2 * i + 1)], 0.2, {0.9, 0.1, 0.1});
  }
};

TEST(Renderer, RejectsBadSizesAnEnvWithoutDrawingAndAStateItCannotDraw) {
  reg::EnvInfo info = info_of("reacher");
  const auto spec = spec_of("reacher", 4);
  EXPECT_FALSE(render::Renderer::create(info, spec, 481, 480).has_value());
  EXPECT_FALSE(render::Renderer::create(info, spec, 32, 32).has_value());
  const auto small = render::Renderer::create(info, spec_of("reacher", 2), 480, 480);
  ASSERT_FALSE(small.has_value());
  EXPECT_EQ(small.error().describe(), "env reacher has nq 2, the renderer needs 4");
  const auto none = render::Renderer::create(reg::EnvInfo{}, spec_of("plain", 2), 480, 480);
  ASSERT_FALSE(none.has_value());
  EXPECT_EQ(none.error().describe(), "env plain has no drawing");
}

TEST(Renderer, DrawsAnyEnvThroughItsOwnScene) {
  reg::EnvInfo info;
  info.make_scene = [] { return std::unique_ptr<reg::Scene>(std::make_unique<DotScene>()); };
  const auto spec = spec_of("dot", 2);
  auto r = render::Renderer::create(info, spec, 128, 128);
  ASSERT_TRUE(r.has_value()) << r.error().describe();
  const auto& im = r->draw(state(spec, {0.5, -0.5}), 0);
  auto [x, y] = to_pixel(0.5, -0.5, -1, 1, -1, 1, 128, 128);
  EXPECT_TRUE(reddish(pixel(im, x, y)));
  auto [ox, oy] = to_pixel(-0.5, 0.5, -1, 1, -1, 1, 128, 128);
  EXPECT_FALSE(reddish(pixel(im, ox, oy)));
}

TEST(Renderer, ReacherTargetAndArmAreWhereTheStateSaysAndTheFrameDependsOnIt) {
  const reg::EnvInfo info = info_of("reacher");
  const auto spec = spec_of("reacher", 4);
  auto r = render::Renderer::create(info, spec, 480, 480);
  ASSERT_TRUE(r.has_value()) << r.error().describe();
  const auto& im = r->draw(state(spec, {0.0, 0.0, -0.15, 0.12}), 0);
  ASSERT_EQ(im.width, 480);
  ASSERT_EQ(im.rgb.size(), 480u * 480u * 3u);
  auto [tx, ty] = to_pixel(-0.15, 0.12, -0.36, 0.36, -0.36, 0.36, 480, 480);
  EXPECT_TRUE(reddish(pixel(im, tx, ty))) << "target";
  auto [lx, ly] = to_pixel(0.15, 0.0, -0.36, 0.36, -0.36, 0.36, 480, 480);  // middle of link1, arm along +x
  EXPECT_TRUE(bluish(pixel(im, lx, ly))) << "arm";
  const std::vector<std::uint8_t> first = im.rgb;
  r->draw(state(spec, {1.0, -0.5, -0.15, 0.12}), 0);
  EXPECT_NE(first, r->image().rgb);
  auto [mx, my] = to_pixel(0.15, 0.0, -0.36, 0.36, -0.36, 0.36, 480, 480);
  EXPECT_FALSE(bluish(pixel(r->image(), mx, my))) << "the arm moved away";
  ASSERT_TRUE(r->write_png(out_dir() + "/reacher.png").has_value());
}

TEST(Renderer, PendulumPoleTipsTowardPlusXForPositiveTheta) {
  const reg::EnvInfo info = info_of("inverted-pendulum");
  const auto spec = spec_of("inverted-pendulum", 2);
  auto r = render::Renderer::create(info, spec, 480, 480);
  ASSERT_TRUE(r.has_value());
  const double th = 0.5;
  const auto& im = r->draw(state(spec, {0.3, th}), 0);
  const double px = 0.3 + 0.5 * std::sin(th), pz = 0.5 * std::cos(th);
  auto [x, y] = to_pixel(px, pz, -1.45, 1.45, -1.1, 1.8, 480, 480);
  const auto p = pixel(im, x, y);
  EXPECT_GT(p[0], 150);
  EXPECT_GT(p[1], 150);
  EXPECT_LT(p[2], 60) << "yellow pole";
  auto [mx, my] = to_pixel(0.3 - 0.5 * std::sin(th), pz, -1.45, 1.45, -1.1, 1.8, 480, 480);
  EXPECT_GT(pixel(im, mx, my)[2], 200) << "mirror side is floor";
  ASSERT_TRUE(r->write_png(out_dir() + "/pendulum.png").has_value());
}

TEST(Renderer, MazeWallsBallAndGoal) {
  // U_MAZE (docs/environments.md §4.3): "#####", "#...#", "###.#", "#...#", "#####".
  const reg::EnvInfo info = info_of("pointmaze-umaze");
  const auto spec = spec_of("pointmaze-umaze", 2, 2);
  auto r = render::Renderer::create(info, spec, 480, 480);
  ASSERT_TRUE(r.has_value());
  // Ball at cell (3,1) centre (-1,-1), goal at cell (1,1) centre (-1, 1).
  r->draw(state(spec, {-1.0, -1.0}, {-1.0, 1.0}), 0, {.step = 0});
  const auto& im = r->draw(state(spec, {-0.5, -1.0}, {-1.0, 1.0}), 0, {.step = 1});
  auto at = [&](double wx, double wy) {
    auto [x, y] = to_pixel(wx, wy, -2.5, 2.5, -2.5, 2.5, 480, 480);
    return pixel(im, x, y);
  };
  const auto wall = at(0.0, 0.0);  // cell (2,2) is a wall
  EXPECT_LT(wall[0], 120);
  EXPECT_LT(wall[2], 140);
  EXPECT_TRUE(reddish(at(-1.0, 1.0))) << "goal";
  EXPECT_TRUE(bluish(at(-0.5, -1.0))) << "ball";
  EXPECT_GT(at(1.0, 1.0)[0], 200) << "free cell is floor";
  ASSERT_TRUE(r->write_png(out_dir() + "/maze.png").has_value());
}
