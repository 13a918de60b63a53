#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../../test_scratch.h"
import mimic.core;
import mimic.learners.tensorboard;

namespace {

namespace tb = mimic::learners::tensorboard;

std::string only_file(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path().string());
  return files.size() == 1 ? files[0] : "";
}

TEST(Events, ScalarsReadBackInOrderWithTheirSteps) {
  const std::string dir = test_scratch::per_test("tb");
  {
    auto w = tb::EventWriter::open(dir);
    ASSERT_TRUE(w) << w.error().describe();
    EXPECT_NE(w->path().find("/events.out.tfevents."), std::string::npos);
    w->scalar("train/loss", 0, 1.5);
    w->scalar("train/loss", 10, 0.25);
    w->scalar("eval/success_rate", 10, 0.75);
    ASSERT_TRUE(w->flush());
    w->scalar("train/loss", 20, 0.125);  // flushed by the destructor
  }
  const std::string path = only_file(dir);
  auto f = tb::read_event_file(path);
  ASSERT_TRUE(f) << f.error().describe();
  EXPECT_EQ(f->file_version, "brain.Event:2");
  ASSERT_EQ(f->scalars.size(), 4u);
  EXPECT_EQ(f->scalars[1].tag, "train/loss");
  EXPECT_EQ(f->scalars[1].step, 10);
  EXPECT_EQ(f->scalars[1].value, 0.25);
  EXPECT_EQ(f->scalars[2].tag, "eval/success_rate");
  EXPECT_EQ(f->scalars[3].step, 20);
  EXPECT_GT(f->scalars[0].wall_time, 1.6e9);
  EXPECT_TRUE(f->restarts.empty());
}

TEST(Events, ResumedWriterMarksTheRestartStep) {
  const std::string dir = test_scratch::per_test("tb");
  {
    auto w = tb::EventWriter::open(dir, 300);
    ASSERT_TRUE(w);
  }
  auto f = tb::read_event_file(only_file(dir));
  ASSERT_TRUE(f);
  EXPECT_EQ(f->restarts, (std::vector<std::int64_t>{300}));
}

TEST(Events, CorruptRecordsAreNamed) {
  const std::string dir = test_scratch::per_test("tb");
  {
    auto w = tb::EventWriter::open(dir);
    ASSERT_TRUE(w);
    w->scalar("x", 1, 2.0);
  }
  const std::string path = only_file(dir);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes[bytes.size() - 6] ^= 0x01;  // a bit inside the last record's Event
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  auto f = tb::read_event_file(path);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, mimic::core::ErrorCode::corrupt);
  EXPECT_NE(f.error().describe().find("record 1: data CRC mismatch"), std::string::npos) << f.error().describe();
  EXPECT_FALSE(tb::EventWriter::open(dir + "/missing/sub"));
}

}  // namespace
