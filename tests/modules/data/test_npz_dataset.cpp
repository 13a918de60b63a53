#include <string>
#include <vector>
#include "test_support.hpp"
import mimic.checkpoint;

using mimic::checkpoint::NamedTensor;
using mimic::core::ErrorCode;

namespace {

std::string course() { return std::string(MIMIC_TESTDATA) + "/course/reacher_expert_data.npz"; }

std::vector<double> ramp(std::size_t n, double scale = 1.0) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = scale * static_cast<double>(i);
  return v;
}

bool write(const std::string& path, const std::vector<NamedTensor>& arrays) {
  return static_cast<bool>(mimic::checkpoint::write_npz(path, arrays));
}

}  // namespace

TEST(NpzDataset, CourseReacherDataLoadsPerStep) {
  auto d = mimic::data::read_npz_dataset(course());
  ASSERT_TRUE(d) << d.error().describe();
  ASSERT_EQ(d->episodes.size(), 5u);
  EXPECT_FALSE(d->final_observation);  // the course stores T observations per episode, not T + 1
  EXPECT_EQ(d->meta.obs_dim, 11);
  EXPECT_EQ(d->meta.act_dim, 2);
  EXPECT_EQ(d->meta.obs_dtype, mimic::data::Scalar::f64);
  EXPECT_EQ(d->meta.action_dtype, mimic::data::Scalar::f32);
  for (const auto& e : d->episodes) {
    EXPECT_EQ(e.n_steps(), 50);
    EXPECT_EQ(e.truncations.back(), 1);  // the time limit
  }
  // docs/data_formats.md §1.3: returns −1.769, −3.020, −4.916, −3.788, −1.552 (mean −3.009).
  const auto s = mimic::data::compute_stats(*d);
  EXPECT_NEAR(s.return_mean, -3.009, 1e-3);
  EXPECT_NEAR(s.return_min, -4.916, 1e-3);
  EXPECT_NEAR(s.return_max, -1.552, 1e-3);
  const auto p = mimic::data::training_pairs(*d);
  EXPECT_EQ(p.n, 250);
  EXPECT_EQ(p.episode_ends.back(), 250);
  EXPECT_NEAR(p.obs[50 * 11 + 4], 0.0488, 1e-4);  // episode 1's target x
}

TEST(NpzDataset, FlatWithEpisodeEndsOrDones) {
  const std::string dir = test_support::scratch_dir();
  const std::vector<std::int64_t> ends = {3, 7, 10};
  ASSERT_TRUE(write(dir + "/ends.npz", {NamedTensor::from_f64("observations", {10, 3}, ramp(30)),
                                        NamedTensor::from_f64("actions", {10, 1}, ramp(10, 0.5)),
                                        NamedTensor::from_f64("rewards", {10}, ramp(10)),
                                        NamedTensor::from_i64("episode_ends", {3}, ends)}));
  auto d = mimic::data::read_npz_dataset(dir + "/ends.npz");
  ASSERT_TRUE(d) << d.error().describe();
  ASSERT_EQ(d->episodes.size(), 3u);
  EXPECT_EQ(d->episodes[1].n_steps(), 4);
  EXPECT_EQ(d->episodes[1].observations[0], 9.0);
  EXPECT_EQ(d->episodes[2].rewards, (std::vector<double>{7, 8, 9}));
  EXPECT_EQ(d->meta.action_dtype, mimic::data::Scalar::f64);
  std::vector<std::uint8_t> dones(10, 0);
  dones[4] = dones[9] = 1;
  ASSERT_TRUE(write(dir + "/dones.npz", {NamedTensor::from_f32("observations", {10, 3}, std::vector<float>(30, 1.f)),
                                         NamedTensor::from_f32("actions", {10, 2}, std::vector<float>(20, 0.f)),
                                         NamedTensor::from_u8("dones", {10}, dones)}));
  auto e = mimic::data::read_npz_dataset(dir + "/dones.npz");
  ASSERT_TRUE(e) << e.error().describe();
  ASSERT_EQ(e->episodes.size(), 2u);
  EXPECT_EQ(e->episodes[0].n_steps(), 5);
  EXPECT_EQ(e->meta.obs_dtype, mimic::data::Scalar::f32);
}

TEST(NpzDataset, NextObservationsSupplyTheFinalRow) {
  const std::string path = test_support::scratch_dir() + "/next.npz";
  ASSERT_TRUE(write(path, {NamedTensor::from_f64("observations", {2, 3, 2}, ramp(12)),
                           NamedTensor::from_f64("next_observations", {2, 3, 2}, ramp(12, -1)),
                           NamedTensor::from_f32("actions", {2, 3}, std::vector<float>(6, 0.25f))}));
  auto d = mimic::data::read_npz_dataset(path);
  ASSERT_TRUE(d) << d.error().describe();
  EXPECT_TRUE(d->final_observation);
  EXPECT_EQ(d->meta.act_dim, 1);
  const auto& o = d->episodes[1].observations;
  ASSERT_EQ(o.size(), 8u);
  EXPECT_EQ(o[0], 6.0);
  EXPECT_EQ(o[6], -10.0);  // next_observations[1][2]
  EXPECT_EQ(o[7], -11.0);
}

TEST(NpzDataset, ThreeDWithFinalObservations) {
  const std::string path = test_support::scratch_dir() + "/final.npz";
  ASSERT_TRUE(write(path, {NamedTensor::from_f64("observations", {2, 4, 2}, ramp(16)),
                           NamedTensor::from_f32("actions", {2, 3, 1}, std::vector<float>(6, 0.5f))}));
  auto d = mimic::data::read_npz_dataset(path);
  ASSERT_TRUE(d) << d.error().describe();
  EXPECT_TRUE(d->final_observation);
  EXPECT_EQ(d->episodes[1].observations[0], 8.0);
  EXPECT_EQ(mimic::data::training_pairs(*d).n, 6);
}

TEST(NpzDataset, MalformedArraysAreNamed) {
  const std::string dir = test_support::scratch_dir();
  struct Case {
    std::string name;
    std::vector<NamedTensor> arrays;
    std::string why;
  };
  const std::vector<std::int64_t> bad_ends = {3, 2};
  const std::vector<Case> cases = {
      {"noact", {NamedTensor::from_f64("observations", {4, 2}, ramp(8))}, "missing array 'actions'"},
      {"intobs",
       {NamedTensor::from_i64("observations", {2, 1}, std::vector<std::int64_t>{1, 2}),
        NamedTensor::from_f32("actions", {2, 1}, std::vector<float>{0, 0})},
       "'observations' is i64, expected float32 or float64"},
      {"rows",
       {NamedTensor::from_f64("observations", {4, 2}, ramp(8)),
        NamedTensor::from_f32("actions", {3, 1}, std::vector<float>(3, 0))},
       "'actions' has shape [3, 1], observations [4, 2]"},
      {"t",
       {NamedTensor::from_f64("observations", {2, 6, 1}, ramp(12)),
        NamedTensor::from_f32("actions", {2, 3, 1}, std::vector<float>(6, 0))},
       "'observations' has 6 rows per episode, 'actions' 3"},
      {"ends",
       {NamedTensor::from_f64("observations", {4, 2}, ramp(8)),
        NamedTensor::from_f32("actions", {4, 1}, std::vector<float>(4, 0)),
        NamedTensor::from_i64("episode_ends", {2}, bad_ends)},
       "'episode_ends' is not increasing"},
      {"rew",
       {NamedTensor::from_f64("observations", {4, 2}, ramp(8)),
        NamedTensor::from_f32("actions", {4, 1}, std::vector<float>(4, 0)),
        NamedTensor::from_f64("rewards", {5}, ramp(5))},
       "'rewards' has shape [5], expected 4 values"},
  };
  for (const auto& c : cases) {
    const std::string path = dir + "/" + c.name + ".npz";
    ASSERT_TRUE(mimic::checkpoint::write_npz(path, c.arrays));
    auto r = mimic::data::read_npz_dataset(path);
    ASSERT_FALSE(r) << c.name;
    const std::string line = r.error().describe();
    EXPECT_EQ(line.rfind("dataset " + path + ": ", 0), 0u) << line;
    EXPECT_NE(line.find(c.why), std::string::npos) << line;
  }
  const std::string cut = dir + "/cut.npz";
  test_support::truncate_copy(course(), cut, 5000);
  auto r = mimic::data::read_npz_dataset(cut);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().describe().rfind("dataset " + cut + ": ", 0), 0u) << r.error().describe();
}
