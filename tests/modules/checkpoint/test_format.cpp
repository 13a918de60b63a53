#include <filesystem>
#include <limits>
#include <string>
#include <vector>
#include "test_support.hpp"

using mimic::checkpoint::ArchitectureExpectation;
using mimic::checkpoint::Checkpoint;
using mimic::checkpoint::DType;
using mimic::checkpoint::NamedTensor;
using mimic::core::ErrorCode;

TEST(CheckpointFormat, RoundTripIsBitwiseEqual) {
  const std::string path = test_support::scratch_dir() + "/model.ckpt";
  const Checkpoint c = test_support::sample_checkpoint();
  ASSERT_TRUE(mimic::checkpoint::write_checkpoint(path, c));
  auto back = mimic::checkpoint::read_checkpoint(path);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_TRUE(*back == c);
  EXPECT_EQ(back->metadata.at("note").size(), 16u);
  // A restored RNG continues the exact sequence.
  auto a = mimic::core::Rng::from_state(c.rng_states.at("train"));
  auto b = mimic::core::Rng::from_state(back->rng_states.at("train"));
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.normal(), b.normal());
}

TEST(CheckpointFormat, EncodingIsDeterministic) {
  const Checkpoint c = test_support::sample_checkpoint();
  auto x = mimic::checkpoint::encode_checkpoint(c);
  auto y = mimic::checkpoint::encode_checkpoint(c);
  ASSERT_TRUE(x && y);
  EXPECT_EQ(*x, *y);
}

TEST(CheckpointFormat, EmptyCheckpointRoundTrips) {
  const std::string path = test_support::scratch_dir() + "/empty.ckpt";
  ASSERT_TRUE(mimic::checkpoint::write_checkpoint(path, Checkpoint{}));
  auto back = mimic::checkpoint::read_checkpoint(path);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_TRUE(*back == Checkpoint{});
}

TEST(CheckpointFormat, AtomicWriteLeavesNoTemporaryAndReplacesOldFile) {
  const std::string dir = test_support::scratch_dir();
  const std::string path = dir + "/best.ckpt";
  Checkpoint c = test_support::sample_checkpoint();
  ASSERT_TRUE(mimic::checkpoint::write_checkpoint(path, c));
  c.metadata["env"] = "second";
  ASSERT_TRUE(mimic::checkpoint::write_checkpoint(path, c));
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename(), "best.ckpt");
  }
  EXPECT_EQ(files, 1u);
  EXPECT_EQ(mimic::checkpoint::read_checkpoint(path)->metadata.at("env"), "second");
}

TEST(CheckpointFormat, NonFiniteParameterIsRefusedAndOldFileKept) {
  const std::string path = test_support::scratch_dir() + "/last_good.ckpt";
  Checkpoint c = test_support::sample_checkpoint();
  ASSERT_TRUE(mimic::checkpoint::write_checkpoint(path, c));
  c.parameters[1].f32_mut()[2] = std::numeric_limits<float>::quiet_NaN();
  auto r = mimic::checkpoint::write_checkpoint(path, c);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::numeric);
  EXPECT_NE(r.error().describe().find(path), std::string::npos);
  EXPECT_NE(r.error().describe().find("trunk.0.bias"), std::string::npos);
  EXPECT_NE(r.error().describe().find("index 2"), std::string::npos);
  auto back = mimic::checkpoint::read_checkpoint(path);
  ASSERT_TRUE(back);
  EXPECT_TRUE(*back == test_support::sample_checkpoint());
}

TEST(CheckpointFormat, DuplicateOrInconsistentTensorsAreRefused) {
  Checkpoint c = test_support::sample_checkpoint();
  c.parameters.push_back(c.parameters[0]);
  auto r = mimic::checkpoint::encode_checkpoint(c);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("duplicate tensor name 'trunk.0.weight'"), std::string::npos);
  Checkpoint d = test_support::sample_checkpoint();
  d.parameters[0].shape = {7, 11};
  auto s = mimic::checkpoint::encode_checkpoint(d);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::invalid_argument);
}

TEST(CheckpointFormat, WriteIntoMissingDirectoryFailsWithPath) {
  const std::string path = test_support::scratch_dir() + "/no/such/dir/x.ckpt";
  auto r = mimic::checkpoint::write_checkpoint(path, test_support::sample_checkpoint());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::io);
  EXPECT_NE(r.error().describe().find(path), std::string::npos);
}

TEST(CheckpointArchitecture, MatchingExpectationPasses) {
  const Checkpoint c = test_support::sample_checkpoint();
  ArchitectureExpectation e;
  // Same JSON, different key order and spacing.
  e.architecture = R"({ "hidden": [6], "act_dim": 2, "obs_dim": 11, "policy": "mlp" })";
  e.parameters = {{"trunk.0.bias", DType::f32, {6}}, {"trunk.0.weight", DType::f32, {6, 11}}};
  auto ok = mimic::checkpoint::expect_architecture(c, e);
  EXPECT_TRUE(ok) << ok.error().describe();
}

TEST(CheckpointArchitecture, JsonDifferenceIsNamed) {
  const Checkpoint c = test_support::sample_checkpoint();
  ArchitectureExpectation e;
  e.architecture = R"({"policy":"mlp","obs_dim":10,"act_dim":2,"hidden":[6]})";
  auto r = mimic::checkpoint::expect_architecture(c, e);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::mismatch);
  EXPECT_NE(r.error().message.find("/obs_dim: file has 11, expected 10"), std::string::npos) << r.error().message;
}

TEST(CheckpointArchitecture, ShapeDtypeMissingAndExtraAreNamed) {
  const Checkpoint c = test_support::sample_checkpoint();
  ArchitectureExpectation e;
  e.parameters = {{"trunk.0.bias", DType::f32, {6}}, {"trunk.0.weight", DType::f32, {64, 11}}};
  auto r = mimic::checkpoint::expect_architecture(c, e);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("'trunk.0.weight' has shape [6, 11], expected [64, 11]"), std::string::npos);
  e.parameters = {{"trunk.0.bias", DType::f64, {6}}, {"trunk.0.weight", DType::f32, {6, 11}}};
  EXPECT_NE(mimic::checkpoint::expect_architecture(c, e).error().message.find("is f32, expected f64"),
            std::string::npos);
  e.parameters = {{"trunk.0.weight", DType::f32, {6, 11}}};
  EXPECT_NE(mimic::checkpoint::expect_architecture(c, e).error().message.find("unexpected parameter 'trunk.0.bias'"),
            std::string::npos);
  e.parameters = {
      {"trunk.0.bias", DType::f32, {6}}, {"trunk.0.weight", DType::f32, {6, 11}}, {"head.w", DType::f32, {2}}};
  EXPECT_NE(mimic::checkpoint::expect_architecture(c, e).error().message.find("missing parameter 'head.w'"),
            std::string::npos);
}

TEST(CheckpointArchitecture, ReadWithExpectationNamesPathAndCause) {
  const std::string path = test_support::scratch_dir() + "/arch.ckpt";
  ASSERT_TRUE(mimic::checkpoint::write_checkpoint(path, test_support::sample_checkpoint()));
  ArchitectureExpectation e;
  e.architecture = R"({"policy":"gaussian","obs_dim":11,"act_dim":2,"hidden":[6]})";
  auto r = mimic::checkpoint::read_checkpoint(path, e);
  ASSERT_FALSE(r);
  const std::string line = r.error().describe();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(line.rfind("checkpoint " + path + ": architecture mismatch", 0), 0u) << line;
  EXPECT_NE(line.find("/policy"), std::string::npos);
}
