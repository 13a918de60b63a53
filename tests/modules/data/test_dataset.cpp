#include <string>
#include <vector>
#include "test_support.hpp"

using mimic::core::ErrorCode;
using mimic::data::Dataset;

TEST(Dataset, SyntheticValidates) {
  const Dataset d = test_support::synthetic(6);
  auto ok = mimic::data::validate(d);
  EXPECT_TRUE(ok) << ok.error().describe();
  EXPECT_EQ(mimic::data::total_steps(d), 3 + 4 + 5 + 6 + 7 + 3);
}

TEST(Dataset, ValidateNamesEpisodeAndArray) {
  Dataset d = test_support::synthetic(3);
  d.episodes[1].actions.pop_back();
  auto r = mimic::data::validate(d);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::mismatch);
  EXPECT_EQ(r.error().message, "episode 1: actions has 7 values, expected 4 x 2");
  Dataset e = test_support::synthetic(3);
  e.episodes[2].observations.resize(e.episodes[2].observations.size() - 4);
  EXPECT_EQ(mimic::data::validate(e).error().message, "episode 2: observations has 20 values, expected 6 x 4");
  Dataset f = test_support::synthetic(2);
  f.episodes[0].truncations.push_back(0);
  EXPECT_NE(mimic::data::validate(f).error().message.find("truncations has 4 rows"), std::string::npos);
}

TEST(Dataset, TrainingPairsDropTheFinalObservation) {
  const Dataset d = test_support::synthetic(3);
  const auto p = mimic::data::training_pairs(d);
  EXPECT_EQ(p.n, 3 + 4 + 5);
  EXPECT_EQ(p.obs.size(), static_cast<std::size_t>(p.n * 4));
  EXPECT_EQ(p.actions.size(), static_cast<std::size_t>(p.n * 2));
  EXPECT_EQ(p.episode_ends, (std::vector<std::int64_t>{3, 7, 12}));
  // Row 3 is the first observation of episode 1, not episode 0's final row.
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(p.obs[static_cast<std::size_t>(3 * 4 + c)],
              static_cast<float>(d.episodes[1].observations[static_cast<std::size_t>(c)]));
    EXPECT_EQ(p.obs[static_cast<std::size_t>(2 * 4 + c)],
              static_cast<float>(d.episodes[0].observations[static_cast<std::size_t>(2 * 4 + c)]));
  }
  EXPECT_EQ(p.actions[7 * 2 + 1], static_cast<float>(d.episodes[2].actions[1]));
}

TEST(Dataset, TrainingPairsUseEveryRowWithoutFinalObservations) {
  Dataset d = test_support::synthetic(2);
  d.final_observation = false;
  for (auto& e : d.episodes) e.observations.resize(e.observations.size() - 4);
  ASSERT_TRUE(mimic::data::validate(d));
  const auto p = mimic::data::training_pairs(d);
  EXPECT_EQ(p.n, 7);
  EXPECT_EQ(p.obs[3 * 4], static_cast<float>(d.episodes[1].observations[0]));
}

TEST(Dataset, CheckDimsMessage) {
  const Dataset d = test_support::synthetic(1, 8, 2);
  auto r = mimic::data::check_dims(d, "demo.h5", 10, 2);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().describe(), "dataset demo.h5: obs_dim 8 != env obs_dim 10");
  EXPECT_EQ(mimic::data::check_dims(d, "demo.h5", 8, 3).error().describe(),
            "dataset demo.h5: act_dim 2 != env act_dim 3");
  EXPECT_TRUE(mimic::data::check_dims(d, "demo.h5", 8, 2));
}

TEST(DatasetStats, ReturnsSuccessAndLabels) {
  Dataset d = test_support::synthetic(6);
  const auto s = mimic::data::compute_stats(d);
  EXPECT_EQ(s.episodes, 6);
  EXPECT_EQ(s.steps, 28);
  EXPECT_EQ(s.min_length, 3);
  EXPECT_EQ(s.max_length, 7);
  double sum = 0, lo = 1e9, hi = -1e9;
  for (const auto& e : d.episodes) {
    double r = 0;
    for (double x : e.rewards) r += x;
    sum += r, lo = std::min(lo, r), hi = std::max(hi, r);
  }
  EXPECT_DOUBLE_EQ(s.return_mean, sum / 6);
  EXPECT_DOUBLE_EQ(s.return_min, lo);
  EXPECT_DOUBLE_EQ(s.return_max, hi);
  EXPECT_EQ(s.successes, 4);  // k % 3 != 0 for k = 0..5
  EXPECT_EQ(s.success_source, "infos/success");
  EXPECT_EQ(s.labels.at("route").at("left"), 3);
  EXPECT_EQ(s.labels.at("route").at("right"), 3);
  const std::string text = mimic::data::format_stats(s);
  EXPECT_NE(text.find("episodes: 6\n"), std::string::npos) << text;
  EXPECT_NE(text.find("success rate: 0.667 (4/6, from infos/success)"), std::string::npos) << text;
  EXPECT_NE(text.find("route: left 3 (50.0%), right 3 (50.0%)"), std::string::npos) << text;
}

TEST(DatasetStats, SuccessFallsBackToLastTermination) {
  Dataset d = test_support::synthetic(4);
  for (auto& e : d.episodes) e.success.clear();
  const auto s = mimic::data::compute_stats(d);
  EXPECT_EQ(s.successes, 2);  // even episodes terminate on their last step
  EXPECT_EQ(s.success_source, "terminations");
  EXPECT_EQ(mimic::data::compute_stats(Dataset{}).episodes, 0);
}
