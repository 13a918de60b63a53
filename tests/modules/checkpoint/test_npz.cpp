#include <cmath>
#include <filesystem>
#include <string>
#include <vector>
#include "test_support.hpp"

using mimic::checkpoint::DType;
using mimic::checkpoint::NamedTensor;
using mimic::core::ErrorCode;

namespace {

std::vector<NamedTensor> sample_tensors() {
  std::vector<float> w(2 * 3);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = static_cast<float>(i) * 0.25f - 1.f;
  std::vector<double> obs(2 * 4 * 3);
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = std::sin(static_cast<double>(i));
  const std::vector<std::int64_t> ends = {4, 8};
  const std::vector<std::uint8_t> flags = {0, 1, 1};
  const std::vector<double> scalar = {-2.5};
  return {NamedTensor::from_f32("trunk.0.weight", {2, 3}, w), NamedTensor::from_f64("observations", {2, 4, 3}, obs),
          NamedTensor::from_i64("episode_ends", {2}, ends),   NamedTensor::from_u8("flags", {3}, flags),
          NamedTensor::from_f64("scalar", {}, scalar),        NamedTensor::zeros("empty", DType::f32, {0, 5})};
}

std::string course_npz() { return std::string(MIMIC_TESTDATA) + "/course/reacher_expert_data.npz"; }

std::vector<std::byte> bytes_of(std::string_view s) {
  std::vector<std::byte> b(s.size());
  std::memcpy(b.data(), s.data(), s.size());
  return b;
}

// A .npy file with a hand-written header (padded to 64 like NumPy) and `data_bytes` zero bytes.
std::vector<std::byte> npy_with_header(std::string header, std::size_t data_bytes) {
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string s = std::string("\x93NUMPY\x01\x00", 8);
  s += static_cast<char>(header.size() & 0xff);
  s += static_cast<char>(header.size() >> 8);
  s += header;
  s.append(data_bytes, '\0');
  return bytes_of(s);
}

}  // namespace

TEST(Npy, HeaderIsWhatNumPyWrites) {
  const auto t = sample_tensors()[0];
  const auto b = mimic::checkpoint::encode_npy(t);
  const std::string s(reinterpret_cast<const char*>(b.data()), b.size());
  EXPECT_EQ(s.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t header_len = static_cast<unsigned char>(s[8]) | (static_cast<unsigned char>(s[9]) << 8);
  EXPECT_EQ((10 + header_len) % 64, 0u);
  const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
  EXPECT_EQ(s.substr(10, dict.size()), dict);
  EXPECT_EQ(s.find_first_not_of(' ', 10 + dict.size()), 10 + header_len - 1);  // space padding, then '\n'
  EXPECT_EQ(s[10 + header_len - 1], '\n');
  EXPECT_EQ(b.size(), 10 + header_len + 24);
  const auto one = mimic::checkpoint::encode_npy(sample_tensors()[2]);
  EXPECT_NE(std::string(reinterpret_cast<const char*>(one.data()), one.size()).find("'shape': (2,), }"),
            std::string::npos);
}

TEST(Npy, DecodeRejectsWhatItCannotRepresent) {
  struct Case {
    std::string header;
    std::size_t bytes;
    std::string why;
  };
  const std::vector<Case> cases = {
      {"{'descr': '<f8', 'fortran_order': True, 'shape': (2, 2), }", 32, "Fortran-order"},
      {"{'descr': '>f8', 'fortran_order': False, 'shape': (2,), }", 16, "dtype '>f8' is not supported"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }", 16, "needs 24 bytes, the file holds 16"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (2,), 'x': 1}", 16, "unknown key 'x'"},
      {"{'descr': __import__('os').system('true'), 'fortran_order': False, 'shape': (1,), }", 8,
       "descr is not a string"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999, 99999999999, 99999999999), }", 8, "overflow"},
      {"{'descr': '<f8', 'fortran_order': False}", 8, "lacks"},
  };
  for (const auto& c : cases) {
    auto r = mimic::checkpoint::decode_npy(npy_with_header(c.header, c.bytes), "x");
    ASSERT_FALSE(r) << c.header;
    EXPECT_NE(r.error().describe().find(c.why), std::string::npos) << r.error().describe();
  }
  EXPECT_FALSE(mimic::checkpoint::decode_npy(bytes_of("PK\x03\x04"), "x"));
}

TEST(Npz, RoundTripAllDtypes) {
  const std::string path = test_support::scratch_dir() + "/weights.npz";
  const auto tensors = sample_tensors();
  ASSERT_TRUE(mimic::checkpoint::write_npz(path, tensors));
  auto back = mimic::checkpoint::read_npz(path);
  ASSERT_TRUE(back) << back.error().describe();
  ASSERT_EQ(back->size(), tensors.size());
  for (std::size_t i = 0; i < tensors.size(); ++i) EXPECT_TRUE((*back)[i] == tensors[i]) << tensors[i].name;
}

TEST(Npz, ArchiveIsStoredZipOfNpyMembersAndDeterministic) {
  const std::string dir = test_support::scratch_dir();
  const auto tensors = sample_tensors();
  ASSERT_TRUE(mimic::checkpoint::write_npz(dir + "/a.npz", tensors));
  ASSERT_TRUE(mimic::checkpoint::write_npz(dir + "/b.npz", tensors));
  const auto a = test_support::slurp(dir + "/a.npz");
  EXPECT_EQ(a, test_support::slurp(dir + "/b.npz"));
  // Local file header of the first member: signature, method 0 (stored), then its name.
  ASSERT_GT(a.size(), 64u);
  EXPECT_EQ(test_support::peek<std::uint32_t>(a, 0), 0x04034b50u);
  EXPECT_EQ(test_support::peek<std::uint16_t>(a, 8), 0u);
  const auto name_len = test_support::peek<std::uint16_t>(a, 26);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(a.data()) + 30, name_len), "trunk.0.weight.npy");
  const std::size_t data_at = 30 + name_len + test_support::peek<std::uint16_t>(a, 28);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(a.data()) + data_at, 6), "\x93NUMPY");
}

TEST(Npz, ReadsTheCourseReacherData) {
  auto arrays = mimic::checkpoint::read_npz(course_npz());
  ASSERT_TRUE(arrays) << arrays.error().describe();
  const auto* obs = mimic::checkpoint::find_tensor(*arrays, "observations");
  const auto* act = mimic::checkpoint::find_tensor(*arrays, "actions");
  const auto* rew = mimic::checkpoint::find_tensor(*arrays, "rewards");
  ASSERT_TRUE(obs && act && rew);
  EXPECT_EQ(obs->dtype, DType::f64);
  EXPECT_EQ(obs->shape, (std::vector<std::int64_t>{5, 50, 11}));
  EXPECT_EQ(act->dtype, DType::f32);
  EXPECT_EQ(act->shape, (std::vector<std::int64_t>{5, 50, 2}));
  EXPECT_EQ(rew->shape, (std::vector<std::int64_t>{5, 50}));
  // Facts from docs/data_formats.md §1.3: per-trajectory returns and the first target.
  const std::vector<double> returns = {-1.769, -3.020, -4.916, -3.788, -1.552};
  const auto r = rew->to_f64();
  for (int e = 0; e < 5; ++e) {
    double sum = 0;
    for (int t = 0; t < 50; ++t) sum += r[static_cast<std::size_t>(e * 50 + t)];
    EXPECT_NEAR(sum, returns[static_cast<std::size_t>(e)], 1e-3);
  }
  EXPECT_NEAR(obs->f64()[4], 0.1276, 1e-4);
  EXPECT_NEAR(obs->f64()[5], -0.0871, 1e-4);
  float lo = 1, hi = -1;
  for (std::size_t i = 0; i < act->f32().size(); i += 2) {
    lo = std::min(lo, act->f32()[i]);
    hi = std::max(hi, act->f32()[i]);
  }
  EXPECT_NEAR(lo, -0.38483, 1e-5);
  EXPECT_NEAR(hi, 0.39852, 1e-5);
}

TEST(Npz, ReadsNumPyCompressedBoolAndInt32) {
  auto arrays = mimic::checkpoint::read_npz(std::string(MIMIC_TESTDATA) + "/data/numpy_compressed_mixed.npz");
  ASSERT_TRUE(arrays) << arrays.error().describe();
  const auto* a = mimic::checkpoint::find_tensor(*arrays, "a");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->shape, (std::vector<std::int64_t>{3, 4}));
  for (int i = 0; i < 12; ++i) EXPECT_EQ(a->f32()[static_cast<std::size_t>(i)], 0.5f * static_cast<float>(i));
  const auto* flags = mimic::checkpoint::find_tensor(*arrays, "flags");
  ASSERT_TRUE(flags && flags->dtype == DType::u8);
  EXPECT_EQ(std::vector<std::uint8_t>(flags->u8().begin(), flags->u8().end()), (std::vector<std::uint8_t>{1, 0, 1}));
  const auto* ends = mimic::checkpoint::find_tensor(*arrays, "ends");
  ASSERT_TRUE(ends && ends->dtype == DType::i64);
  EXPECT_EQ(ends->i64()[1], 7);
  const auto* scalar = mimic::checkpoint::find_tensor(*arrays, "scalar");
  ASSERT_TRUE(scalar && scalar->shape.empty());
  EXPECT_EQ(scalar->f64()[0], 2.5);
  EXPECT_EQ(mimic::checkpoint::find_tensor(*arrays, "big")->numel(), 5000);
}

TEST(Npz, TruncatedOrDamagedArchivesGiveOneLine) {
  const std::string dir = test_support::scratch_dir();
  ASSERT_TRUE(mimic::checkpoint::write_npz(dir + "/ok.npz", sample_tensors()));
  const auto good = test_support::slurp(dir + "/ok.npz");
  std::vector<std::byte> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2));
  test_support::spit(dir + "/cut.npz", cut);
  auto r = mimic::checkpoint::read_npz(dir + "/cut.npz");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().describe().rfind(dir + "/cut.npz: ", 0), 0u) << r.error().describe();
  auto flipped = good;
  const auto name_len = test_support::peek<std::uint16_t>(good, 26);
  flipped[30 + name_len + 64 + 5] ^= std::byte{0x10};  // inside the first member's array data
  test_support::spit(dir + "/flip.npz", flipped);
  auto f = mimic::checkpoint::read_npz(dir + "/flip.npz");
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::corrupt);
  EXPECT_NE(f.error().describe().find("trunk.0.weight.npy is damaged"), std::string::npos) << f.error().describe();
  auto missing = mimic::checkpoint::read_npz(dir + "/none.npz");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::not_found);
}
