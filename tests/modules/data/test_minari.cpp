#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>
#include "test_support.hpp"

using mimic::core::ErrorCode;
using mimic::data::Dataset;
using test_support::H5;

namespace {

std::string error_of(const mimic::core::Expected<Dataset>& r) {
  EXPECT_FALSE(r);
  if (r) return {};
  const std::string line = r.error().describe();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  return line;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A Minari-0.4-style file written with the raw C API: root attributes, fixed-length strings,
// seed "None", episodes created out of lexical order, 12 episodes so episode_10 sorts before
// episode_2 lexically.
void write_minari04(const std::string& path, int episodes) {
  H5 f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  test_support::raw_attr_int(f.id, "total_episodes", episodes);
  test_support::raw_attr_int(f.id, "total_steps", episodes * 3);
  test_support::raw_attr_fixed_string(f.id, "dataset_id", "pointmaze-umaze-v1");
  test_support::raw_attr_fixed_string(f.id, "minari_version", "0.4.3");
  test_support::raw_attr_fixed_string(
      f.id, "action_space",
      R"({"type": "Box", "dtype": "float32", "shape": [2], "low": [-1.0, -1.0], "high": [1.0, 1.0]})");
  test_support::raw_attr_fixed_string(f.id, "env_spec", R"({"id": "PointMaze_UMaze-v3", "max_episode_steps": 300})");
  for (int k = episodes - 1; k >= 0; --k) {
    const std::string name = "episode_" + std::to_string(k);
    H5 g(H5Gcreate2(f.id, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    test_support::raw_attr_int(g.id, "id", k);
    test_support::raw_attr_int(g.id, "total_steps", 3);
    test_support::raw_attr_fixed_string(g.id, "seed", "None");
    H5 obs(H5Gcreate2(g.id, "observations", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    std::vector<double> o(4 * 4), a(3 * 2), goal(4 * 2);
    for (std::size_t i = 0; i < o.size(); ++i) o[i] = k * 100 + static_cast<double>(i);
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = 0.25 * static_cast<double>(i) - 0.5;
    for (std::size_t i = 0; i < goal.size(); ++i) goal[i] = -k - 0.5 * static_cast<double>(i);
    test_support::raw_write(obs.id, "observation", {4, 4}, o);
    test_support::raw_write(obs.id, "desired_goal", {4, 2}, goal);
    test_support::raw_write(g.id, "actions", {3, 2}, a, H5T_IEEE_F32LE);
    test_support::raw_write(g.id, "rewards", {3}, {0.0, 0.0, 1.0});
    test_support::raw_write_bool(g.id, "terminations", {3}, {0, 0, 0});
    test_support::raw_write_bool(g.id, "truncations", {3}, {0, 0, 1});
    H5 infos(H5Gcreate2(g.id, "infos", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    test_support::raw_write_bool(infos.id, "success", {4}, {0, 0, 0, 1});
  }
}

}  // namespace

TEST(Minari, Hdf5RoundTripIsBitwise) {
  const std::string path = test_support::scratch_dir() + "/demo.h5";
  const Dataset d = test_support::synthetic(12);
  auto ok = mimic::data::write_minari_hdf5(path, d);
  ASSERT_TRUE(ok) << ok.error().describe();
  auto back = mimic::data::read_minari(path);
  ASSERT_TRUE(back) << back.error().describe();
  test_support::expect_same_episodes(d, *back);
  EXPECT_EQ(back->meta.env_name, "pointmaze-course");
  EXPECT_EQ(back->meta.algorithm, "waypoint");
  EXPECT_EQ(back->meta.source, "mimic collect");
  EXPECT_EQ(back->meta.obs_dim, 4);
  EXPECT_EQ(back->meta.act_dim, 2);
  EXPECT_EQ(back->meta.seed, 42);
  EXPECT_EQ(back->meta.obs_dtype, mimic::data::Scalar::f64);
  EXPECT_EQ(back->meta.action_dtype, mimic::data::Scalar::f32);
  EXPECT_EQ(back->meta.action_low, d.meta.action_low);
  EXPECT_EQ(back->meta.action_high, d.meta.action_high);
  EXPECT_EQ(back->meta.extra.at("noise"), "0.1");
  EXPECT_EQ(back->meta.dataset_id, "mimic/pointmaze-course/waypoint-v0");
  // A second write of the read-back dataset produces the same episodes again.
  ASSERT_TRUE(mimic::data::write_minari_hdf5(path + "2", *back));
  test_support::expect_same_episodes(d, *mimic::data::read_minari(path + "2"));
}

TEST(Minari, FileLayoutIsMinariMainData) {
  const std::string path = test_support::scratch_dir() + "/demo.h5";
  ASSERT_TRUE(mimic::data::write_minari_hdf5(path, test_support::synthetic(3)));
  H5 f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  ASSERT_GE(f.id, 0);
  H5 d(H5Dopen2(f.id, "episode_2/terminations", H5P_DEFAULT));
  H5 t(H5Dget_type(d.id));
  ASSERT_EQ(H5Tget_class(t.id), H5T_ENUM);
  EXPECT_EQ(H5Tget_size(t.id), 1u);
  std::int8_t v = -1;
  EXPECT_GE(H5Tenum_valueof(t.id, "TRUE", &v), 0);
  EXPECT_EQ(v, 1);
  EXPECT_GE(H5Tenum_valueof(t.id, "FALSE", &v), 0);
  EXPECT_EQ(v, 0);
  H5 obs(H5Dopen2(f.id, "episode_2/observations", H5P_DEFAULT));
  H5 space(H5Dget_space(obs.id));
  hsize_t dims[2] = {0, 0};
  ASSERT_EQ(H5Sget_simple_extent_dims(space.id, dims, nullptr), 2);
  EXPECT_EQ(dims[0], 6u);  // n_steps + 1 for the 5-step episode
  EXPECT_EQ(dims[1], 4u);
  H5 act(H5Dopen2(f.id, "episode_2/actions", H5P_DEFAULT));
  H5 at(H5Dget_type(act.id));
  EXPECT_EQ(H5Tget_class(at.id), H5T_FLOAT);
  EXPECT_EQ(H5Tget_size(at.id), 4u);
  H5 g(H5Gopen2(f.id, "episode_2", H5P_DEFAULT));
  for (const char* attr : {"id", "total_steps", "seed", "rewards_sum", "rewards_mean", "rewards_std", "rewards_max",
                           "rewards_min", "route"})
    EXPECT_GT(H5Aexists(g.id, attr), 0) << attr;
  std::int64_t steps = 0;
  H5 a(H5Aopen(g.id, "total_steps", H5P_DEFAULT));
  H5Aread(a.id, H5T_NATIVE_INT64, &steps);
  EXPECT_EQ(steps, 5);
  EXPECT_GT(H5Lexists(f.id, "episode_2/infos/success", H5P_DEFAULT), 0);
}

TEST(Minari, DictObservationsRoundTripAsGroups) {
  const std::string path = test_support::scratch_dir() + "/dict.h5";
  Dataset d = test_support::synthetic(3, 8, 2);
  d.meta.obs_keys = {{"achieved_goal", 2}, {"desired_goal", 2}, {"observation", 4}};
  ASSERT_TRUE(mimic::data::write_minari_hdf5(path, d));
  auto back = mimic::data::read_minari(path);
  ASSERT_TRUE(back) << back.error().describe();
  test_support::expect_same_episodes(d, *back);
  ASSERT_EQ(back->meta.obs_keys.size(), 3u);
  EXPECT_EQ(back->meta.obs_keys[2].name, "observation");
  // Selecting keys reorders the columns.
  mimic::data::ReadOptions only;
  only.obs_keys = {"observation", "achieved_goal"};
  auto sel = mimic::data::read_minari(path, only);
  ASSERT_TRUE(sel) << sel.error().describe();
  EXPECT_EQ(sel->meta.obs_dim, 6);
  const auto& src = d.episodes[1].observations;
  const auto& got = sel->episodes[1].observations;
  for (int c = 0; c < 4; ++c) EXPECT_EQ(got[static_cast<std::size_t>(6 + c)], src[static_cast<std::size_t>(8 + 4 + c)]);
  EXPECT_EQ(got[6 + 4], src[8]);
  only.obs_keys = {"velocity"};
  EXPECT_NE(error_of(mimic::data::read_minari(path, only)).find("observation key 'velocity' not found"),
            std::string::npos);
}

TEST(Minari, PerStepDatasetRoundTripsWithItsFlag) {
  const std::string path = test_support::scratch_dir() + "/perstep.h5";
  Dataset d = test_support::synthetic(2);
  d.final_observation = false;
  for (auto& e : d.episodes) e.observations.resize(e.observations.size() - 4);
  ASSERT_TRUE(mimic::data::write_minari_hdf5(path, d));
  auto back = mimic::data::read_minari(path);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_FALSE(back->final_observation);
  test_support::expect_same_episodes(d, *back);
  auto dir = mimic::data::write_minari_dir(test_support::scratch_dir() + "/m", d);
  ASSERT_FALSE(dir);
  EXPECT_EQ(dir.error().code, ErrorCode::unsupported);
}

TEST(Minari, DirectoryHasMetadataJson) {
  const std::string dir = test_support::scratch_dir() + "/mimic-pointmaze";
  const Dataset d = test_support::synthetic(5);
  auto ok = mimic::data::write_minari_dir(dir, d);
  ASSERT_TRUE(ok) << ok.error().describe();
  ASSERT_TRUE(std::filesystem::exists(dir + "/data/main_data.hdf5"));
  const auto j = nlohmann::json::parse(read_text(dir + "/data/metadata.json"));
  EXPECT_EQ(j["total_episodes"], 5);
  EXPECT_EQ(j["total_steps"], mimic::data::total_steps(d));
  EXPECT_EQ(j["data_format"], "hdf5");
  EXPECT_EQ(j["dataset_id"], "mimic/pointmaze-course/waypoint-v0");
  EXPECT_EQ(j["algorithm_name"], "waypoint");
  for (const char* key :
       {"observation_space", "action_space", "env_spec", "eval_env_spec", "jpeg_encoding", "minari_version", "author",
        "author_email", "code_permalink", "description", "requirements", "dataset_size"})
    EXPECT_TRUE(j.contains(key)) << key;
  // Space values are JSON strings containing JSON, with Python's bare -Infinity tokens.
  ASSERT_TRUE(j["observation_space"].is_string());
  const std::string obs_space = j["observation_space"].get<std::string>();
  EXPECT_NE(obs_space.find("\"low\": [-Infinity, -Infinity, -Infinity, -Infinity]"), std::string::npos) << obs_space;
  EXPECT_NE(j["action_space"].get<std::string>().find("\"dtype\": \"float32\""), std::string::npos);
  // Reading the directory, the data/ folder or the file all give the same dataset.
  for (const std::string& p : {dir, dir + "/data", dir + "/data/main_data.hdf5"}) {
    auto back = mimic::data::read_minari(p);
    ASSERT_TRUE(back) << back.error().describe();
    test_support::expect_same_episodes(d, *back);
    EXPECT_EQ(back->meta.action_high, d.meta.action_high);
  }
}

TEST(Minari, DefaultIdHasNoColonAndSpecsPassThrough) {
  // Minari rejects ':' in ids: an algorithm "expert:course" names the id's last part "expert".
  const std::string dir = test_support::scratch_dir() + "/colon";
  Dataset d = test_support::synthetic(2);
  d.meta.algorithm = "expert:course";
  d.meta.extra["expert_mode"] = "course";
  d.meta.env_spec = R"({"id": "Reacher-v4", "entry_point": "gymnasium.envs.mujoco.reacher_v4:ReacherEnv"})";
  d.meta.eval_env_spec = R"({"id": "Reacher-v4", "max_episode_steps": 50})";
  d.meta.requirements = {"mujoco>=2.3.3"};
  ASSERT_TRUE(mimic::data::write_minari_dir(dir, d));
  const auto j = nlohmann::json::parse(read_text(dir + "/data/metadata.json"));
  EXPECT_EQ(j["dataset_id"], "mimic/pointmaze-course/expert-v0");
  EXPECT_EQ(j["algorithm_name"], "expert:course");
  EXPECT_EQ(j["mimic_expert_mode"], "course");
  EXPECT_EQ(j["env_spec"], d.meta.env_spec);
  EXPECT_EQ(j["eval_env_spec"], d.meta.eval_env_spec);
  EXPECT_EQ(j["requirements"], nlohmann::json::array({"mujoco>=2.3.3"}));
  // mimic's own env name (mimic_env) is read back, not the Gymnasium id of env_spec.
  auto back = mimic::data::read_minari(dir);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_EQ(back->meta.env_name, "pointmaze-course");
  // Without a spec the env is only named: no entry point, and the eval spec is the same.
  d.meta.env_spec.clear();
  d.meta.eval_env_spec.clear();
  ASSERT_TRUE(mimic::data::write_minari_dir(dir + "2", d));
  const auto k = nlohmann::json::parse(read_text(dir + "2/data/metadata.json"));
  const auto spec = nlohmann::json::parse(k["env_spec"].get<std::string>());
  EXPECT_EQ(spec["id"], "pointmaze-course");
  EXPECT_TRUE(spec["entry_point"].is_null());
  EXPECT_EQ(k["eval_env_spec"], k["env_spec"]);
}

TEST(Minari, ReadsMinari04RootAttributesInNumericOrder) {
  const std::string path = test_support::scratch_dir() + "/main_data.hdf5";
  write_minari04(path, 12);
  auto d = mimic::data::read_minari(path);
  ASSERT_TRUE(d) << d.error().describe();
  ASSERT_EQ(d->episodes.size(), 12u);
  // Columns: desired_goal (2) then observation (4); observation[0] of episode k is 100 k.
  for (int k = 0; k < 12; ++k) EXPECT_EQ(d->episodes[static_cast<std::size_t>(k)].observations[2], k * 100) << k;
  EXPECT_EQ(d->meta.dataset_id, "pointmaze-umaze-v1");
  EXPECT_EQ(d->meta.env_name, "PointMaze_UMaze-v3");
  EXPECT_EQ(d->meta.extra.at("minari_version"), "0.4.3");
  EXPECT_EQ(d->meta.action_low, (std::vector<double>{-1.0, -1.0}));
  EXPECT_FALSE(d->episodes[0].seed.has_value());  // seed "None"
  // Dict keys sorted by name: desired_goal (2) then observation (4).
  EXPECT_EQ(d->meta.obs_dim, 6);
  EXPECT_EQ(d->meta.obs_keys[0].name, "desired_goal");
  EXPECT_EQ(d->episodes[3].observations[0], -3.0);
  EXPECT_EQ(d->episodes[3].observations[2], 300.0);
  EXPECT_EQ(d->episodes[5].success, (std::vector<std::uint8_t>{0, 0, 0, 1}));
  EXPECT_EQ(d->meta.action_dtype, mimic::data::Scalar::f32);
  const auto s = mimic::data::compute_stats(*d);
  EXPECT_EQ(s.successes, 12);
  mimic::data::ReadOptions first;
  first.max_episodes = 2;
  EXPECT_EQ(mimic::data::read_minari(path, first)->episodes.size(), 2u);
}

TEST(Minari, EpisodeCountWithoutMetadataScansNumerically) {
  const std::string path = test_support::scratch_dir() + "/bare.h5";
  write_minari04(path, 11);
  H5 f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
  H5Adelete(f.id, "total_episodes");
  H5Adelete(f.id, "total_steps");
  H5Fclose(f.id);
  f.id = -1;
  auto d = mimic::data::read_minari(path);
  ASSERT_TRUE(d) << d.error().describe();
  ASSERT_EQ(d->episodes.size(), 11u);
  EXPECT_EQ(d->episodes[10].observations[2], 1000.0);
  EXPECT_EQ(d->episodes[2].observations[2], 200.0);
}

TEST(Minari, MetadataJsonWithPythonSpecialTokens) {
  // Python's json.dump writes NaN/Infinity as bare tokens, at the top level and inside the
  // space strings; the reader must accept both.
  const std::string dir = test_support::scratch_dir() + "/py";
  const Dataset d = test_support::synthetic(2);
  ASSERT_TRUE(mimic::data::write_minari_dir(dir, d));
  const std::string meta = R"({"dataset_id": "D4RL/pointmaze/umaze-v2", "total_episodes": 2, "total_steps": )" +
                           std::to_string(mimic::data::total_steps(d)) + R"(, "data_format": "hdf5",
    "ref_min_score": NaN, "ref_max_score": Infinity, "algorithm_name": "QIteration",
    "action_space": "{\"type\": \"Box\", \"dtype\": \"float32\", \"shape\": [2], \"low\": [-Infinity, -1.0], \"high\": [1.0, NaN]}",
    "description": "a \"quoted\" NaN inside a string stays text"})";
  std::ofstream(dir + "/data/metadata.json") << meta;
  auto back = mimic::data::read_minari(dir);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_EQ(back->meta.dataset_id, "D4RL/pointmaze/umaze-v2");
  EXPECT_EQ(back->meta.algorithm, "QIteration");
  EXPECT_EQ(back->meta.extra.at("ref_min_score"), "NaN");
  EXPECT_EQ(back->meta.extra.at("description"), "a \"quoted\" NaN inside a string stays text");
  ASSERT_EQ(back->meta.action_low.size(), 2u);
  EXPECT_TRUE(std::isinf(back->meta.action_low[0]) && back->meta.action_low[0] < 0);
  EXPECT_TRUE(std::isnan(back->meta.action_high[1]));
  std::ofstream(dir + "/data/metadata.json") << "{\"total_episodes\": 2,";
  auto bad = mimic::data::read_minari(dir);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().describe().find("metadata.json is not a JSON object"), std::string::npos);
}

TEST(Minari, WritesAreByteIdentical) {
  // Same dataset, same binary → the same file bytes (no timestamps in object headers).
  const std::string dir = test_support::scratch_dir();
  const Dataset d = test_support::synthetic(4);
  ASSERT_TRUE(mimic::data::write_minari_hdf5(dir + "/a.h5", d));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // HDF5 timestamps have 1 s resolution
  ASSERT_TRUE(mimic::data::write_minari_hdf5(dir + "/b.h5", d));
  EXPECT_EQ(read_text(dir + "/a.h5"), read_text(dir + "/b.h5"));
}
