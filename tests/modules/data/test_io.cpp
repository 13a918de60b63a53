#include <fstream>
#include <string>
#include <vector>
#include "test_support.hpp"

using mimic::core::ErrorCode;
using mimic::data::Format;

TEST(ReadDataset, DetectsEveryLayout) {
  const std::string dir = test_support::scratch_dir();
  const auto d = test_support::synthetic(3);
  ASSERT_TRUE(mimic::data::write_minari_hdf5(dir + "/a.h5", d));
  ASSERT_TRUE(mimic::data::write_minari_dir(dir + "/m", d));
  EXPECT_EQ(*mimic::data::detect_format(dir + "/a.h5"), Format::minari);
  EXPECT_EQ(*mimic::data::detect_format(dir + "/m"), Format::minari);
  const std::string course = std::string(MIMIC_TESTDATA) + "/course/reacher_expert_data.npz";
  EXPECT_EQ(*mimic::data::detect_format(course), Format::npz);
  {
    test_support::H5 f(H5Fcreate((dir + "/d4rl.hdf5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    test_support::raw_write(f.id, "observations", {3, 4}, std::vector<double>(12, 0.0));
    test_support::raw_write(f.id, "actions", {3, 2}, std::vector<double>(6, 0.0));
    test_support::raw_write(f.id, "rewards", {3}, std::vector<double>(3, 0.0));
    test_support::raw_write_bool(f.id, "terminals", {3}, {0, 0, 0});
  }
  EXPECT_EQ(*mimic::data::detect_format(dir + "/d4rl.hdf5"), Format::d4rl);
  for (const std::string& p : {dir + "/a.h5", dir + "/m", course, dir + "/d4rl.hdf5"}) {
    auto r = mimic::data::read_dataset(p);
    EXPECT_TRUE(r) << r.error().describe();
  }
  test_support::expect_same_episodes(d, *mimic::data::read_dataset(dir + "/m"));
}

TEST(ReadDataset, UnknownAndMissingFiles) {
  const std::string dir = test_support::scratch_dir();
  std::ofstream(dir + "/x.csv") << "a,b\n";
  auto r = mimic::data::read_dataset(dir + "/x.csv");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::unsupported);
  EXPECT_EQ(r.error().describe(),
            "dataset " + dir + "/x.csv: not an HDF5 file, .npz archive or Minari directory (unrecognised first bytes)");
  auto m = mimic::data::read_dataset(dir + "/none.h5");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::not_found);
  EXPECT_EQ(m.error().describe(), "dataset " + dir + "/none.h5: cannot open: No such file or directory");
}
