// Shared helpers for the mimic.data tests: scratch directories, a seeded synthetic dataset,
// bitwise comparison, and a tiny raw-HDF5 writer used to forge foreign and broken files
// independently of mimic's own writer.
#pragma once
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../../test_scratch.h"
import mimic.core;
import mimic.data;

namespace test_support {

inline std::string scratch_dir() { return test_scratch::per_test("mimic-data"); }

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// A dataset like `mimic collect` produces: float64 observations with a final row, float32
// actions, success infos, one info column, labels and seeds. Lengths vary per episode.
inline mimic::data::Dataset synthetic(int episodes, std::int64_t obs_dim = 4, std::int64_t act_dim = 2,
                                      std::uint64_t seed = 7) {
  mimic::core::Rng rng(seed);
  mimic::data::Dataset d;
  d.meta.env_name = "pointmaze-course";
  d.meta.algorithm = "waypoint";
  d.meta.source = "mimic collect";
  d.meta.obs_dim = obs_dim;
  d.meta.act_dim = act_dim;
  d.meta.seed = 42;
  d.meta.action_low.assign(static_cast<std::size_t>(act_dim), -1.0);
  d.meta.action_high.assign(static_cast<std::size_t>(act_dim), 1.0);
  d.meta.extra["noise"] = "0.1";
  for (int k = 0; k < episodes; ++k) {
    mimic::data::Episode e;
    e.id = k;
    e.seed = 1000 + k;
    const std::int64_t n = 3 + k % 5;
    for (std::int64_t i = 0; i < (n + 1) * obs_dim; ++i) e.observations.push_back(rng.normal());
    // float32-representable values, as a float32 action dataset holds
    for (std::int64_t i = 0; i < n * act_dim; ++i) e.actions.push_back(static_cast<float>(rng.uniform(-1, 1)));
    for (std::int64_t i = 0; i < n; ++i) e.rewards.push_back(-rng.uniform());
    e.terminations.assign(static_cast<std::size_t>(n), 0);
    e.truncations.assign(static_cast<std::size_t>(n), 0);
    (k % 2 == 0 ? e.terminations : e.truncations).back() = 1;
    e.success.assign(static_cast<std::size_t>(n + 1), 0);
    e.success.back() = k % 3 != 0;
    mimic::data::InfoColumn goal;
    goal.rows = n + 1;
    goal.dim = 2;
    for (std::int64_t i = 0; i < goal.rows * 2; ++i) goal.values.push_back(rng.uniform());
    e.infos["goal"] = goal;
    e.labels["route"] = k % 2 == 0 ? "left" : "right";
    d.episodes.push_back(std::move(e));
  }
  return d;
}

inline void expect_same_episodes(const mimic::data::Dataset& a, const mimic::data::Dataset& b) {
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  EXPECT_EQ(a.final_observation, b.final_observation);
  for (std::size_t k = 0; k < a.episodes.size(); ++k) {
    const auto& x = a.episodes[k];
    const auto& y = b.episodes[k];
    SCOPED_TRACE("episode " + std::to_string(k));
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.seed, y.seed);
    EXPECT_TRUE(bitwise_equal(x.observations, y.observations));
    EXPECT_TRUE(bitwise_equal(x.actions, y.actions));
    EXPECT_TRUE(bitwise_equal(x.rewards, y.rewards));
    EXPECT_EQ(x.terminations, y.terminations);
    EXPECT_EQ(x.truncations, y.truncations);
    EXPECT_EQ(x.success, y.success);
    EXPECT_EQ(x.labels, y.labels);
    ASSERT_EQ(x.infos.size(), y.infos.size());
    for (const auto& [key, c] : x.infos) {
      ASSERT_TRUE(y.infos.count(key)) << key;
      const auto& d = y.infos.at(key);
      EXPECT_EQ(c.rows, d.rows);
      EXPECT_EQ(c.dim, d.dim);
      EXPECT_EQ(c.flat, d.flat);
      EXPECT_TRUE(bitwise_equal(c.values, d.values)) << key;
    }
  }
}

// ---- raw HDF5, for foreign layouts and deliberately broken files -------------------------------

struct H5 {
  hid_t id;
  explicit H5(hid_t i) : id(i) {}
  ~H5() {
    if (id < 0) return;
    switch (H5Iget_type(id)) {
      case H5I_FILE:
        H5Fclose(id);
        break;
      case H5I_GROUP:
        H5Gclose(id);
        break;
      case H5I_DATASET:
        H5Dclose(id);
        break;
      case H5I_DATASPACE:
        H5Sclose(id);
        break;
      case H5I_DATATYPE:
        H5Tclose(id);
        break;
      case H5I_GENPROP_LST:
        H5Pclose(id);
        break;
      case H5I_ATTR:
        H5Aclose(id);
        break;
      default:
        break;
    }
  }
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
};

// Writes `values` (converted by HDF5 from double) as a dataset of `file_type`; `gzip` > 0 chunks
// and deflates it like D4RL's files.
inline void raw_write(hid_t loc, const char* name, std::vector<hsize_t> dims, const std::vector<double>& values,
                      hid_t file_type = H5T_IEEE_F64LE, int gzip = 0) {
  H5 space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  H5 dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (gzip > 0) {
    H5Pset_chunk(dcpl.id, static_cast<int>(dims.size()), dims.data());
    H5Pset_deflate(dcpl.id, static_cast<unsigned>(gzip));
  }
  H5 d(H5Dcreate2(loc, name, file_type, space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT));
  ASSERT_GE(d.id, 0) << name;
  if (!values.empty()) ASSERT_GE(H5Dwrite(d.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
}

// A bool dataset exactly as h5py writes numpy bool: an enum over int8 {FALSE = 0, TRUE = 1}.
inline void raw_write_bool(hid_t loc, const char* name, std::vector<hsize_t> dims, const std::vector<std::int8_t>& v,
                           int gzip = 0) {
  H5 type(H5Tenum_create(H5T_NATIVE_INT8));
  const std::int8_t f = 0, t = 1;
  H5Tenum_insert(type.id, "FALSE", &f);
  H5Tenum_insert(type.id, "TRUE", &t);
  H5 space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  H5 dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (gzip > 0) {
    H5Pset_chunk(dcpl.id, static_cast<int>(dims.size()), dims.data());
    H5Pset_deflate(dcpl.id, static_cast<unsigned>(gzip));
  }
  H5 d(H5Dcreate2(loc, name, type.id, space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT));
  ASSERT_GE(d.id, 0) << name;
  if (!v.empty()) ASSERT_GE(H5Dwrite(d.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
}

inline void raw_attr_int(hid_t obj, const char* name, std::int64_t v) {
  H5 space(H5Screate(H5S_SCALAR));
  H5 a(H5Acreate2(obj, name, H5T_STD_I64LE, space.id, H5P_DEFAULT, H5P_DEFAULT));
  H5Awrite(a.id, H5T_NATIVE_INT64, &v);
}

// A fixed-length ASCII string attribute (NumPy bytes), as older writers produce.
inline void raw_attr_fixed_string(hid_t obj, const char* name, const std::string& v) {
  H5 type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id, v.size() + 1);
  H5 space(H5Screate(H5S_SCALAR));
  H5 a(H5Acreate2(obj, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT));
  H5Awrite(a.id, type.id, v.c_str());
}

inline void truncate_copy(const std::string& from, const std::string& to, std::uintmax_t keep) {
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(to, keep);
}

}  // namespace test_support
