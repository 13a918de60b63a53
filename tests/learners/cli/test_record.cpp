#include <gtest/gtest.h>

#include "run_mimic.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>
import mimic.core;
import mimic.data;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.learners.cli;

namespace cli = mimic::learners::cli;
namespace data = mimic::data;
namespace reg = mimic::envs::registry;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(MIMIC_BINARY_DIR) / "test_scratch" / ("record_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Recorded {
  std::unique_ptr<mimic::envs::Env> env;
  reg::EnvInfo info;
  data::Dataset ds;
};

Recorded record(const std::string& name, int episodes, std::uint64_t seed, int max_steps = 0) {
  cli::EnvFlags flags;
  flags.env = name;
  flags.expert = true;
  flags.max_steps = max_steps;
  auto setup = cli::build_env(flags, true);
  EXPECT_TRUE(setup.has_value());
  Recorded r;
  r.ds = cli::collect_dataset(*setup->env, setup->expert.get(), setup->info, {episodes, seed, "expert"});
  r.env = std::move(setup->env);
  r.info = setup->info;
  return r;
}

}  // namespace

TEST(Record, EpisodesHaveMinariShapesAndTheStateInfos) {
  for (const std::string& name : reg::env_names()) {
    const Recorded r = record(name, 3, 5, 40);
    ASSERT_TRUE(data::validate(r.ds).has_value()) << name;
    const auto& spec = r.env->spec();
    for (const auto& ep : r.ds.episodes) {
      const auto n = ep.n_steps();
      EXPECT_GT(n, 0);
      EXPECT_LE(n, 40);
      EXPECT_EQ(static_cast<std::int64_t>(ep.observations.size()), (n + 1) * spec.obs_dim);
      EXPECT_EQ(ep.infos.at("qpos").rows, n + 1);
      EXPECT_EQ(ep.infos.at("qvel").dim, spec.nv);
      EXPECT_EQ(static_cast<std::int64_t>(ep.success.size()), n + 1);
      EXPECT_TRUE(ep.terminations.back() || ep.truncations.back()) << "the episode ends on its last step";
      for (const double a : ep.actions) EXPECT_EQ(a, static_cast<double>(static_cast<float>(a))) << "float32 actions";
    }
    EXPECT_EQ(r.ds.episodes[0].seed, 5);
    EXPECT_FALSE(r.ds.episodes[1].seed.has_value()) << "later episodes continue the stream (Minari semantics)";
  }
}

TEST(Record, SameSeedSameDatasetDifferentSeedDifferent) {
  for (const std::string& name : reg::env_names()) {
    const Recorded a = record(name, 2, 9), b = record(name, 2, 9), c = record(name, 2, 10);
    EXPECT_EQ(a.ds.episodes[1].observations, b.ds.episodes[1].observations) << name;
    EXPECT_EQ(a.ds.episodes[1].actions, b.ds.episodes[1].actions) << name;
    EXPECT_NE(a.ds.episodes[0].observations, c.ds.episodes[0].observations) << name;
  }
}

TEST(Record, ReplayOfOwnDataIsExactAndAPerturbedActionDeviates) {
  for (const std::string& name : reg::env_names()) {
    Recorded r = record(name, 2, 1, 30);
    for (std::size_t k = 0; k < r.ds.episodes.size(); ++k) {
      auto rep = cli::replay_episode(*r.env, r.info, r.ds, k);
      ASSERT_TRUE(rep.has_value()) << rep.error().describe();
      EXPECT_LE(rep->max_state_deviation, 1e-12) << name;
      EXPECT_EQ(rep->max_state_deviation, 0.0) << name << ": same binary, same arithmetic";
      EXPECT_EQ(rep->max_obs_deviation, 0.0);
      EXPECT_EQ(rep->max_reward_deviation, 0.0);
      EXPECT_EQ(rep->first_deviating_step, -1);
    }
    auto& ep = r.ds.episodes[0];
    ASSERT_GT(ep.n_steps(), 6) << name;
    const std::size_t act_dim = static_cast<std::size_t>(r.env->spec().act_dim);
    // Push the applied (clamped) control to the opposite end of the box: a real change even
    // when the expert's action is saturated.
    const auto& spec = r.env->spec();
    double& a = ep.actions[5 * act_dim];
    const double c = std::clamp(a, spec.act_low[0], spec.act_high[0]);
    a = c > 0.5 * (spec.act_low[0] + spec.act_high[0]) ? spec.act_low[0] : spec.act_high[0];
    auto rep = cli::replay_episode(*r.env, r.info, r.ds, 0);
    ASSERT_TRUE(rep.has_value());
    EXPECT_GT(rep->max_state_deviation, 1e-9) << name;
    EXPECT_EQ(rep->first_deviating_step, 5) << name;
  }
}

TEST(Record, ReplayNeedsTheStateInfos) {
  const auto names = reg::env_names();
  if (names.empty()) GTEST_SKIP();
  Recorded r = record(names[0], 1, 0);
  r.ds.episodes[0].infos.erase("qvel");
  auto rep = cli::replay_episode(*r.env, r.info, r.ds, 0);
  ASSERT_FALSE(rep.has_value());
  EXPECT_NE(rep.error().describe().find("episode 0: no infos/qpos"), std::string::npos) << rep.error().describe();
  auto out_of_range = cli::replay_episode(*r.env, r.info, r.ds, 4);
  ASSERT_FALSE(out_of_range.has_value());
  EXPECT_NE(out_of_range.error().describe().find("episode 4 out of range"), std::string::npos);
}

// The round trip through files and the binary: collect -> dataset info -> replay.
TEST(Record, CollectInfoReplayRoundTripThroughTheBinary) {
  const auto names = reg::env_names();
  if (names.empty()) GTEST_SKIP() << "no env module built yet";
  const fs::path dir = scratch("roundtrip");
  for (const std::string& name : names) {
    const std::string file = (dir / (name + ".h5")).string(), minari = (dir / (name + "-minari")).string();
    const auto c = run_mimic::run({"collect", "--env", name, "--expert", "--episodes", "4", "--seed", "2",
                                   "--max-steps", "60", "--out", file, "--minari-dir", minari});
    ASSERT_EQ(c.status, 0) << c.err;
    EXPECT_TRUE(fs::exists(fs::path(minari) / "data" / "main_data.hdf5"));
    EXPECT_TRUE(fs::exists(fs::path(minari) / "data" / "metadata.json"));
    const auto info = run_mimic::run({"dataset", "info", file});
    ASSERT_EQ(info.status, 0) << info.err;
    EXPECT_NE(info.out.find("episodes: 4"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("env: " + name), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("success rate: "), std::string::npos) << info.out;
    const auto rep =
        run_mimic::run({"replay", "--env", name, "--max-steps", "60", "--dataset", file, "--tolerance", "1e-12"});
    ASSERT_EQ(rep.status, 0) << rep.out << rep.err;
    EXPECT_NE(rep.out.find("replayed 4 episode(s)"), std::string::npos) << rep.out;
    EXPECT_NE(rep.out.find("max state deviation 0\n"), std::string::npos) << rep.out;
    // The in-memory recording and the file agree value for value.
    const Recorded r = record(name, 4, 2, 60);
    auto back = data::read_dataset(file, cli::read_options_for(r.info));  // dict observations in the env's order
    ASSERT_TRUE(back.has_value()) << back.error().describe();
    ASSERT_EQ(back->episodes.size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(back->episodes[k].actions, r.ds.episodes[k].actions);
      EXPECT_EQ(back->episodes[k].observations, r.ds.episodes[k].observations);
      EXPECT_EQ(back->episodes[k].rewards, r.ds.episodes[k].rewards);
    }
  }
}

TEST(Record, BadDatasetInputIsExitTwoNamingThePath) {
  const auto names = reg::env_names();
  if (names.empty()) GTEST_SKIP();
  const fs::path dir = scratch("bad");
  const auto missing = run_mimic::run({"dataset", "info", "nope/missing.h5"});
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("nope/missing.h5"), std::string::npos) << missing.err;
  const std::string junk = (dir / "junk.h5").string();
  ASSERT_TRUE(cli::write_text_atomic(junk, "this is not HDF5").has_value());
  const auto corrupt = run_mimic::run({"replay", "--env", names[0], "--dataset", junk});
  EXPECT_EQ(corrupt.status, 2);
  EXPECT_EQ(std::count(corrupt.err.begin(), corrupt.err.end(), '\n'), 1) << corrupt.err;
  EXPECT_NE(corrupt.err.find(junk), std::string::npos) << corrupt.err;
  // A dataset of another env: the sizes (or the name) do not fit.
  if (names.size() >= 3) {
    const std::string file = (dir / "a.h5").string();
    ASSERT_EQ(run_mimic::run({"collect", "--env", names[0], "--expert", "--episodes", "1", "--out", file}).status, 0);
    const auto wrong = run_mimic::run({"replay", "--env", names[2], "--dataset", file});
    EXPECT_EQ(wrong.status, 2);
    EXPECT_NE(wrong.err.find("dataset " + file + ": "), std::string::npos) << wrong.err;
  }
  // collect into an existing directory path is refused and nothing is left behind.
  const auto onto_dir =
      run_mimic::run({"collect", "--env", names[0], "--expert", "--episodes", "1", "--out", dir.string()});
  EXPECT_EQ(onto_dir.status, 2);
  EXPECT_NE(onto_dir.err.find("is a directory"), std::string::npos) << onto_dir.err;
}

TEST(Record, TwoRouteDemonstrationsAreLabelledAndInfoReportsTheSplit) {
  const auto names = reg::env_names();
  if (std::find(names.begin(), names.end(), "pointmaze-course") == names.end())
    GTEST_SKIP() << "envs.point_maze not built";
  const fs::path dir = scratch("two_route");
  const std::string file = (dir / "two.h5").string();
  const auto c = run_mimic::run({"collect", "--env", "pointmaze-course", "--expert", "--expert-mode", "two-route",
                                 "--episodes", "16", "--seed", "3", "--out", file});
  ASSERT_EQ(c.status, 0) << c.err;
  auto ds = data::read_dataset(file);
  ASSERT_TRUE(ds.has_value());
  int left = 0, right = 0;
  for (const auto& ep : ds->episodes) {
    const std::string route = ep.labels.at("route");
    left += route == "left";
    right += route == "right";
  }
  EXPECT_EQ(left + right, 16) << "every successful two-route episode enters one corridor";
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
  const auto info = run_mimic::run({"dataset", "info", file});
  ASSERT_EQ(info.status, 0);
  EXPECT_NE(info.out.find("route: left " + std::to_string(left)), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("right " + std::to_string(right)), std::string::npos) << info.out;
  // The course controller (default mode) always takes the left corridor.
  const std::string course = (dir / "course.h5").string();
  ASSERT_EQ(
      run_mimic::run({"collect", "--env", "pointmaze-course", "--expert", "--episodes", "6", "--out", course}).status,
      0);
  const auto course_info = run_mimic::run({"dataset", "info", course});
  EXPECT_NE(course_info.out.find("route: left 6"), std::string::npos) << course_info.out;
}
