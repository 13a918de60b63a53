#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
import mimic.learners.common;

using mimic::learners::Config;
using mimic::learners::ConfigType;

namespace {
Config bc_config() {
  return Config("algo bc", {{"num_epochs", ConfigType::integer, "500", "passes over the dataset"},
                            {"lr", ConfigType::real, "1e-4", "Adam learning rate"},
                            {"deterministic", ConfigType::boolean, "false", "evaluate with the mean action"},
                            {"policy", ConfigType::text, "gaussian", "policy class"}});
}
}  // namespace

TEST(Config, DefaultsAndTypedSets) {
  Config c = bc_config();
  EXPECT_EQ(c.integer("num_epochs"), 500);
  EXPECT_DOUBLE_EQ(c.real("lr"), 1e-4);
  ASSERT_TRUE(c.assign("num_epochs=20"));
  ASSERT_TRUE(c.set("deterministic", "true"));
  EXPECT_EQ(c.integer("num_epochs"), 20);
  EXPECT_TRUE(c.boolean("deterministic"));
  EXPECT_NE(c.to_json().find("\"num_epochs\": 20"), std::string::npos);
}

TEST(Config, UnknownKeyNamesKeyAndListsValidOnes) {
  Config c = bc_config();
  auto r = c.assign("num_epoch=3");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().describe(),
            "unknown config key 'num_epoch' for algo bc; valid: num_epochs, lr, deterministic, policy");
}

// A key that was renamed says what to write instead (old --set lines, --config files, run folders).
TEST(Config, RenamedKeyNamesItsNewName) {
  Config c = bc_config();
  auto r = c.assign("normalize_returns=false");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().describe(),
            "config key 'normalize_returns' was renamed; use return_normalization (true = batch, false = none)");
}

TEST(Config, BadValueNamesTheType) {
  Config c = bc_config();
  auto r = c.set("lr", "fast");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().describe(), "config key 'lr' needs a real, got 'fast'");
  EXPECT_FALSE(c.assign("novalue"));
}

TEST(Config, MergesJsonFileAndReportsThePath) {
  const std::string path = std::string(MIMIC_BINARY_DIR) + "/test_config.json";
  {
    std::ofstream(path) << R"({"num_epochs": 7, "lr": 0.5, "policy": "mlp"})";
  }
  Config c = bc_config();
  ASSERT_TRUE(c.merge_json_file(path));
  EXPECT_EQ(c.integer("num_epochs"), 7);
  EXPECT_EQ(c.text("policy"), "mlp");
  {
    std::ofstream(path) << R"({"epochs": 7})";
  }
  auto r = c.merge_json_file(path);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().describe().rfind(path + ": unknown config key 'epochs'", 0), 0u);
  std::remove(path.c_str());
}
