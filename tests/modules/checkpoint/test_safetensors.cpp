#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>
#include "test_support.hpp"

using mimic::checkpoint::DType;
using mimic::checkpoint::NamedTensor;

namespace {

std::vector<NamedTensor> tensors() {
  const std::vector<float> w = {1.f, 2.f, 3.f, 4.f, 5.f, 6.f};
  const std::vector<double> b = {0.5, -0.5};
  const std::vector<std::int64_t> n = {7};
  return {NamedTensor::from_f32("trunk.0.weight", {2, 3}, w), NamedTensor::from_f64("trunk.0.bias", {2}, b),
          NamedTensor::from_i64("num_batches", {}, n)};
}

}  // namespace

TEST(Safetensors, LayoutFollowsTheFormat) {
  const std::string path = test_support::scratch_dir() + "/m.safetensors";
  ASSERT_TRUE(mimic::checkpoint::write_safetensors(path, tensors(), {{"format", "pt"}}));
  const auto b = test_support::slurp(path);
  const auto n = test_support::peek<std::uint64_t>(b, 0);
  EXPECT_EQ(n % 8, 0u);
  const auto header = nlohmann::json::parse(std::string(reinterpret_cast<const char*>(b.data()) + 8, n));
  EXPECT_EQ(header["__metadata__"]["format"], "pt");
  EXPECT_EQ(header["trunk.0.weight"]["dtype"], "F32");
  EXPECT_EQ(header["trunk.0.weight"]["shape"], nlohmann::json::array({2, 3}));
  EXPECT_EQ(header["trunk.0.weight"]["data_offsets"], nlohmann::json::array({0, 24}));
  EXPECT_EQ(header["trunk.0.bias"]["data_offsets"], nlohmann::json::array({24, 40}));
  EXPECT_EQ(header["num_batches"]["dtype"], "I64");
  EXPECT_EQ(b.size(), 8 + n + 48);
  float first = 0;
  std::memcpy(&first, b.data() + 8 + n + 4, 4);
  EXPECT_EQ(first, 2.f);
}

TEST(Safetensors, RoundTrip) {
  const std::string path = test_support::scratch_dir() + "/m.safetensors";
  ASSERT_TRUE(mimic::checkpoint::write_safetensors(path, tensors(), {{"k", "v"}}));
  std::map<std::string, std::string> meta;
  auto back = mimic::checkpoint::read_safetensors(path, &meta);
  ASSERT_TRUE(back) << back.error().describe();
  ASSERT_EQ(back->size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE((*back)[i] == tensors()[i]);
  EXPECT_EQ(meta.at("k"), "v");
}

TEST(Safetensors, BadOffsetsAndTruncationAreRejected) {
  const std::string dir = test_support::scratch_dir();
  ASSERT_TRUE(mimic::checkpoint::write_safetensors(dir + "/m.safetensors", tensors()));
  auto b = test_support::slurp(dir + "/m.safetensors");
  std::vector<std::byte> cut(b.begin(), b.end() - 3);
  test_support::spit(dir + "/cut.safetensors", cut);
  auto r = mimic::checkpoint::read_safetensors(dir + "/cut.safetensors");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().describe().find(dir + "/cut.safetensors: "), std::string::npos);
  test_support::poke<std::uint64_t>(b, 0, std::uint64_t{1} << 40);
  test_support::spit(dir + "/len.safetensors", b);
  auto l = mimic::checkpoint::read_safetensors(dir + "/len.safetensors");
  ASSERT_FALSE(l);
  EXPECT_NE(l.error().message.find("exceeds the file"), std::string::npos);
}
