#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>
import mimic.core;
import mimic.learners.cli;

namespace cli = mimic::learners::cli;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(MIMIC_BINARY_DIR) / "test_scratch" / ("files_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}
}  // namespace

TEST(AtomicOutput, FileAppearsOnlyOnCommit) {
  const fs::path dir = scratch("commit");
  const std::string target = (dir / "sub" / "out.txt").string();
  {
    auto out = cli::AtomicOutput::create(target, false);
    ASSERT_TRUE(out.has_value()) << out.error().describe();
    std::ofstream(out->temp_path()) << "half";
    EXPECT_FALSE(fs::exists(target));
    // Destroyed without commit: the temp goes away and nothing appears.
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir / "sub"));
  ASSERT_TRUE(cli::write_text_atomic(target, "whole").has_value());
  auto text = cli::read_text(target);
  ASSERT_TRUE(text.has_value());
  EXPECT_EQ(*text, "whole");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "sub"), fs::directory_iterator{}), 1);
}

TEST(AtomicOutput, DirectoryTargetMustBeEmptyAndIsReplacedWhole) {
  const fs::path dir = scratch("dir");
  const std::string target = (dir / "frames").string() + "/";
  {
    auto out = cli::AtomicOutput::create(target, true);
    ASSERT_TRUE(out.has_value());
    std::ofstream(fs::path(out->temp_path()) / "a.png") << "x";
    ASSERT_TRUE(out->commit().has_value());
  }
  EXPECT_TRUE(fs::exists(dir / "frames" / "a.png"));
  auto again = cli::AtomicOutput::create(target, true);
  ASSERT_FALSE(again.has_value());
  EXPECT_NE(again.error().describe().find("not empty"), std::string::npos);
  EXPECT_EQ(again.error().describe().rfind(target, 0), 0u) << "the path as given comes first";
}

TEST(ReadText, MissingFileNamesPathAndCause) {
  auto text = cli::read_text("no/such/file.json");
  ASSERT_FALSE(text.has_value());
  EXPECT_EQ(text.error().describe(), "no/such/file.json: no such file");
}
