// Malformed and truncated Minari files: each error is one line naming the file and what is wrong.

#include <filesystem>
#include <string>
#include <vector>
#include "test_support.hpp"

using mimic::core::ErrorCode;
using mimic::data::Dataset;
using test_support::H5;

namespace {

struct Broken {
  std::string dir = test_support::scratch_dir();
  std::string good = dir + "/good.h5";
  Broken() { EXPECT_TRUE(mimic::data::write_minari_hdf5(good, test_support::synthetic(4))); }

  // Copies the good file, applies `edit` to episode_1 with the raw API, returns the read error.
  template <class Edit>
  std::string edited(const std::string& name, Edit edit, ErrorCode want) {
    const std::string path = dir + "/" + name;
    std::filesystem::copy_file(good, path, std::filesystem::copy_options::overwrite_existing);
    {
      H5 f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
      H5 g(H5Gopen2(f.id, "episode_1", H5P_DEFAULT));
      edit(g.id);
    }
    return error_of(path, want);
  }
  std::string error_of(const std::string& path, ErrorCode want) {
    auto r = mimic::data::read_minari(path);
    EXPECT_FALSE(r) << path << " loaded";
    if (r) return {};
    EXPECT_EQ(r.error().code, want) << r.error().describe();
    const std::string line = r.error().describe();
    EXPECT_EQ(line.find('\n'), std::string::npos);
    EXPECT_EQ(line.rfind("dataset " + path + ": ", 0), 0u) << line;
    return line;
  }
};

}  // namespace

TEST(MinariBroken, MissingFile) {
  Broken b;
  const std::string line = b.error_of(b.dir + "/absent.h5", ErrorCode::not_found);
  EXPECT_NE(line.find("No such file"), std::string::npos) << line;
}

TEST(MinariBroken, NotHdf5) {
  Broken b;
  const std::string path = b.dir + "/text.h5";
  std::ofstream(path) << "observations,actions\n1,2\n";
  EXPECT_NE(b.error_of(path, ErrorCode::corrupt).find("not an HDF5 file"), std::string::npos);
}

TEST(MinariBroken, TruncatedCopies) {
  Broken b;
  const auto size = std::filesystem::file_size(b.good);
  for (std::uintmax_t keep : {std::uintmax_t{100}, size / 3, size / 2, size - 16}) {
    const std::string path = b.dir + "/cut" + std::to_string(keep) + ".h5";
    test_support::truncate_copy(b.good, path, keep);
    auto r = mimic::data::read_minari(path);
    ASSERT_FALSE(r) << "truncated to " << keep << " bytes loaded";
    const std::string line = r.error().describe();
    EXPECT_EQ(line.rfind("dataset " + path + ": ", 0), 0u) << line;
    EXPECT_EQ(line.find('\n'), std::string::npos);
  }
}

TEST(MinariBroken, WrongDtype) {
  Broken b;
  const std::string line = b.edited(
      "dtype.h5",
      [](hid_t g) {
        H5Ldelete(g, "actions", H5P_DEFAULT);
        test_support::raw_write(g, "actions", {4, 2}, std::vector<double>(8, 1.0), H5T_STD_I32LE);
      },
      ErrorCode::mismatch);
  EXPECT_NE(line.find("episode_1: 'actions' has dtype integer of 4 bytes, expected float32 or float64"),
            std::string::npos)
      << line;
}

TEST(MinariBroken, MissingDataset) {
  Broken b;
  const std::string line =
      b.edited("missing.h5", [](hid_t g) { H5Ldelete(g, "truncations", H5P_DEFAULT); }, ErrorCode::not_found);
  EXPECT_NE(line.find("episode_1: missing dataset 'truncations'"), std::string::npos) << line;
}

TEST(MinariBroken, MissingEpisodeGroup) {
  Broken b;
  const std::string path = b.dir + "/gap.h5";
  std::filesystem::copy_file(b.good, path);
  {
    H5 f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    H5Ldelete(f.id, "episode_2", H5P_DEFAULT);
  }
  EXPECT_NE(b.error_of(path, ErrorCode::not_found).find("missing group 'episode_2'"), std::string::npos);
}

TEST(MinariBroken, MismatchedLengths) {
  Broken b;
  std::string line = b.edited(
      "len.h5",
      [](hid_t g) {
        H5Ldelete(g, "actions", H5P_DEFAULT);
        test_support::raw_write(g, "actions", {3, 2}, std::vector<double>(6, 0.5), H5T_IEEE_F32LE);
      },
      ErrorCode::mismatch);
  EXPECT_NE(line.find("episode_1: 'actions' has 3 rows, 'rewards' has 4"), std::string::npos) << line;
  line = b.edited(
      "obs.h5",
      [](hid_t g) {
        H5Ldelete(g, "observations", H5P_DEFAULT);
        test_support::raw_write(g, "observations", {7, 4}, std::vector<double>(28, 0.5));
      },
      ErrorCode::mismatch);
  EXPECT_NE(line.find("'observations' has 7 rows for 4 steps, expected 5"), std::string::npos) << line;
  line = b.edited(
      "steps.h5",
      [](hid_t g) {
        H5Adelete(g, "total_steps");
        test_support::raw_attr_int(g, "total_steps", 9);
      },
      ErrorCode::mismatch);
  EXPECT_NE(line.find("attribute total_steps = 9 but the arrays hold 4 steps"), std::string::npos) << line;
  line = b.edited(
      "width.h5",
      [](hid_t g) {
        H5Ldelete(g, "actions", H5P_DEFAULT);
        test_support::raw_write(g, "actions", {4, 3}, std::vector<double>(12, 0.5), H5T_IEEE_F32LE);
      },
      ErrorCode::mismatch);
  EXPECT_NE(line.find("differ from episode_0's"), std::string::npos) << line;
}

TEST(MinariBroken, BoolOutOfRange) {
  Broken b;
  const std::string line = b.edited(
      "bool.h5",
      [](hid_t g) {
        H5Ldelete(g, "terminations", H5P_DEFAULT);
        test_support::raw_write(g, "terminations", {4}, {0, 0, 2, 0}, H5T_STD_I8LE);
      },
      ErrorCode::corrupt);
  EXPECT_NE(line.find("'terminations' holds 2, expected 0 or 1"), std::string::npos) << line;
}

TEST(MinariBroken, DatasetClaimingMoreThanItStores) {
  // A dataset whose dataspace claims 10^9 rows but was never written: the reader refuses before
  // allocating 32 GB.
  Broken b;
  const std::string line = b.edited(
      "huge.h5",
      [](hid_t g) {
        H5Ldelete(g, "rewards", H5P_DEFAULT);
        const hsize_t dims[1] = {1000000000};
        H5 space(H5Screate_simple(1, dims, nullptr));
        H5 d(H5Dcreate2(g, "rewards", H5T_IEEE_F64LE, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      },
      ErrorCode::corrupt);
  EXPECT_NE(line.find("'rewards' declares shape (1000000000,)"), std::string::npos) << line;
}

TEST(MinariBroken, MetadataTotalStepsMismatch) {
  Broken b;
  const std::string path = b.dir + "/total.h5";
  std::filesystem::copy_file(b.good, path);
  {
    H5 f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    H5Adelete(f.id, "total_steps");
    test_support::raw_attr_int(f.id, "total_steps", 1000);
  }
  EXPECT_NE(b.error_of(path, ErrorCode::mismatch).find("metadata total_steps = 1000"), std::string::npos);
}
