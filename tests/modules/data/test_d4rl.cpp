#include <string>
#include <vector>
#include "test_support.hpp"

using mimic::core::ErrorCode;
using test_support::H5;

namespace {

// A maze2d-style flat file: 10 records, timeouts after records 3 and 6, gzip like D4RL,
// rewards stored (N, 1), float32 everywhere. Record i has observation [i, 10 i, 0.1 i, -0.1 i].
void write_maze2d(const std::string& path, bool with_timeouts = true, bool rewards_2d = true) {
  H5 f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  const hsize_t n = 10;
  std::vector<double> obs, act, rew, goal, qpos;
  for (hsize_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i);
    obs.insert(obs.end(), {x, 10 * x, 0.1 * x, -0.1 * x});
    act.insert(act.end(), {x / 10, -x / 10});
    rew.push_back(i == 3 || i == 6 ? 1.0 : 0.0);
    goal.insert(goal.end(), {3.0, 1.0});
    qpos.insert(qpos.end(), {x, 10 * x});
  }
  test_support::raw_write(f.id, "observations", {n, 4}, obs, H5T_IEEE_F32LE, 4);
  test_support::raw_write(f.id, "actions", {n, 2}, act, H5T_IEEE_F32LE, 4);
  if (rewards_2d)
    test_support::raw_write(f.id, "rewards", {n, 1}, rew, H5T_IEEE_F32LE, 4);
  else
    test_support::raw_write(f.id, "rewards", {n}, rew, H5T_IEEE_F32LE, 4);
  std::vector<std::int8_t> flags(n, 0);
  flags[3] = flags[6] = 1;
  test_support::raw_write_bool(f.id, "terminals", {n}, std::vector<std::int8_t>(n, 0), 4);
  if (with_timeouts) test_support::raw_write_bool(f.id, "timeouts", {n}, flags, 4);
  H5 infos(H5Gcreate2(f.id, "infos", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  test_support::raw_write(infos.id, "goal", {n, 2}, goal, H5T_IEEE_F32LE, 4);
  test_support::raw_write(infos.id, "qpos", {n, 2}, qpos, H5T_IEEE_F32LE, 4);
}

}  // namespace

TEST(D4rl, SplitsOnTimeoutsAndDropsTheTimeoutTransition) {
  const std::string path = test_support::scratch_dir() + "/maze2d-umaze-v1.hdf5";
  write_maze2d(path);
  auto d = mimic::data::read_d4rl(path);
  ASSERT_TRUE(d) << d.error().describe();
  // Segments [0,3], [4,6], [7,9] → 3, 2 and 2 transitions.
  ASSERT_EQ(d->episodes.size(), 3u);
  EXPECT_EQ(d->episodes[0].n_steps(), 3);
  EXPECT_EQ(d->episodes[1].n_steps(), 2);
  EXPECT_EQ(d->episodes[2].n_steps(), 2);
  EXPECT_TRUE(d->final_observation);
  EXPECT_EQ(d->meta.obs_dim, 4);
  EXPECT_EQ(d->meta.act_dim, 2);
  EXPECT_EQ(d->meta.obs_dtype, mimic::data::Scalar::f32);
  EXPECT_EQ(d->meta.source, "d4rl");
  const auto& e1 = d->episodes[1];
  ASSERT_EQ(e1.observations.size(), 12u);
  EXPECT_EQ(e1.observations[0], 4.0);  // record 4 starts episode 1
  EXPECT_EQ(e1.observations[8], 6.0);  // its final observation is record 6
  EXPECT_EQ(e1.actions[0], static_cast<double>(0.4f));
  EXPECT_EQ(e1.rewards, (std::vector<double>{0.0, 0.0}));  // the reward at timeout record 6 is dropped
  EXPECT_EQ(e1.truncations, (std::vector<std::uint8_t>{0, 1}));
  ASSERT_TRUE(e1.infos.count("goal"));
  EXPECT_EQ(e1.infos.at("qpos").rows, 3);
  EXPECT_EQ(e1.infos.at("qpos").values[4], 6.0);
  EXPECT_EQ(mimic::data::total_steps(*d), 7);
}

TEST(D4rl, AcceptsVectorRewardsAndSplitsOnTerminalsWithoutTimeouts) {
  const std::string path = test_support::scratch_dir() + "/flat.hdf5";
  write_maze2d(path, /*with_timeouts=*/false, /*rewards_2d=*/false);
  auto d = mimic::data::read_d4rl(path);
  ASSERT_TRUE(d) << d.error().describe();
  ASSERT_EQ(d->episodes.size(), 1u);  // no terminal is set: one segment, last record dropped
  EXPECT_EQ(d->episodes[0].n_steps(), 9);
}

TEST(D4rl, FrameConversionMatchesEnvsSpec) {
  const std::string path = test_support::scratch_dir() + "/m.hdf5";
  write_maze2d(path);
  auto d = mimic::data::read_d4rl(path);
  ASSERT_TRUE(d);
  // Medium map H = W = 8: x = q + 0.7 - 4, y = 4 - 0.7 - p, vx = vq, vy = -vp.
  mimic::data::d4rl_to_gymnasium_frame(*d, 8, 8);
  const auto& o = d->episodes[1].observations;  // record 4: p = 4, q = 40, vp = 0.4f, vq = -0.4f
  EXPECT_DOUBLE_EQ(o[0], 40.0 + 0.7 - 4.0);
  EXPECT_DOUBLE_EQ(o[1], 4.0 - 0.7 - 4.0);
  EXPECT_DOUBLE_EQ(o[2], static_cast<double>(-0.4f));
  EXPECT_DOUBLE_EQ(o[3], -static_cast<double>(0.4f));
  const auto& g = d->episodes[1].infos.at("goal").values;  // goal cell (3, 1)
  EXPECT_DOUBLE_EQ(g[0], 1.0 + 0.7 - 4.0);
  EXPECT_DOUBLE_EQ(g[1], 4.0 - 0.7 - 3.0);
}

TEST(D4rl, BrokenFilesNameTheProblem) {
  const std::string dir = test_support::scratch_dir();
  const std::string path = dir + "/short.hdf5";
  {
    H5 f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    test_support::raw_write(f.id, "observations", {5, 4}, std::vector<double>(20, 0.0), H5T_IEEE_F32LE, 4);
    test_support::raw_write(f.id, "actions", {5, 2}, std::vector<double>(10, 0.0), H5T_IEEE_F32LE, 4);
    test_support::raw_write(f.id, "rewards", {4}, std::vector<double>(4, 0.0), H5T_IEEE_F32LE, 4);
  }
  auto r = mimic::data::read_d4rl(path);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::mismatch);
  EXPECT_EQ(r.error().describe(),
            "dataset " + path + ": 'rewards' has 4 rows of 1, expected 5 rows, shape (N,) or (N, 1)");
  const std::string good = dir + "/good.hdf5";
  write_maze2d(good);
  const std::string cut = dir + "/cut.hdf5";
  test_support::truncate_copy(good, cut, std::filesystem::file_size(good) - 100);
  auto c = mimic::data::read_d4rl(cut);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().describe().rfind("dataset " + cut + ": ", 0), 0u) << c.error().describe();
}
