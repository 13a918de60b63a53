#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <span>
#include <string>
#include <vector>

import mimic.core;
import mimic.envs.api;
import mimic.envs.reacher;

namespace rc = mimic::envs::reacher;

namespace {

struct Rates {
  double within_01 = 0.0, within_002 = 0.0;
};

Rates run_expert(rc::Version version, const rc::ReacherExpertOptions& options, int episodes, std::uint64_t seed) {
  rc::ReacherOptions o;
  o.version = version;
  auto env = rc::make_reacher(o);
  auto expert = rc::make_reacher_expert(options);
  auto d = env->make_data(episodes);
  env->reset(d, seed);
  expert->prepare(episodes, seed);
  const int ad = 2;
  std::vector<double> actions(episodes * ad);
  for (int t = 0; t < 50; ++t) {
    for (int i = 0; i < episodes; ++i) expert->act(i, env->obs(d, i), std::span<double>(&actions[i * ad], ad));
    env->step(d, actions);
  }
  Rates r;
  for (int i = 0; i < episodes; ++i) {
    EXPECT_TRUE(d.truncated[i]);
    r.within_01 += (d.distance[i] < 0.1) / static_cast<double>(episodes);
    r.within_002 += (d.distance[i] < 0.02) / static_cast<double>(episodes);
  }
  return r;
}

}  // namespace

TEST(ReacherExpert, ReachesTheTargetIn1000SeededEpisodes) {
  for (const auto version : {rc::Version::v5, rc::Version::v4}) {
    const Rates r = run_expert(version, {}, 1000, 31337);
    std::printf("analytic expert (%s): final distance < 0.1 in %.1f %%, < 0.02 in %.1f %% of 1000 episodes\n",
                version == rc::Version::v5 ? "reacher" : "reacher-v4", 100 * r.within_01, 100 * r.within_002);
    EXPECT_GE(r.within_01, 0.99);
    EXPECT_GE(r.within_002, 0.90);
  }
}

TEST(ReacherExpert, NoiseIsSeededAndChangesActions) {
  rc::ReacherExpertOptions noisy;
  noisy.noise_std = 0.3;
  auto a = rc::make_reacher_expert(noisy), b = rc::make_reacher_expert(noisy), clean = rc::make_reacher_expert();
  a->prepare(2, 9);
  b->prepare(2, 9);
  const std::vector<double> obs = {1, 1, 0, 0, 0.1, 0.1, 0, 0, 0.11, -0.1};
  double xa[2], xb[2], xc[2];
  a->act(1, obs, xa);
  b->act(1, obs, xb);
  clean->act(1, obs, xc);
  EXPECT_EQ(xa[0], xb[0]);
  EXPECT_EQ(xa[1], xb[1]);
  EXPECT_NE(xa[0], xc[0]);
  const Rates r = run_expert(rc::Version::v5, noisy, 200, 5);
  std::printf("analytic expert with noise 0.3: < 0.1 in %.1f %%\n", 100 * r.within_01);
  EXPECT_GT(r.within_01, 0.5);
}

TEST(ReacherNpz, BrokenFilesGiveClearErrors) {
  const auto missing = rc::read_npz("/nonexistent/file.npz");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, mimic::core::ErrorCode::not_found);
  // A truncated copy of the real archive.
  std::ifstream in(std::string(MIMIC_TESTDATA) + "/course/reacher_expert_policy.npz", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  const std::string path = std::string(MIMIC_BINARY_DIR) + "/reacher_truncated.npz";
  std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const auto truncated = rc::read_npz(path);
  ASSERT_FALSE(truncated);
  EXPECT_NE(truncated.error().describe().find(path), std::string::npos);
  const auto mlp = rc::make_reacher_course_mlp(path);
  EXPECT_FALSE(mlp);
  // The observations archive is a valid npz but not policy weights.
  const auto wrong = rc::make_reacher_course_mlp(std::string(MIMIC_TESTDATA) + "/course/reacher_expert_data.npz");
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().describe().find("fc0"), std::string::npos) << wrong.error().describe();
}
