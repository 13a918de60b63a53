#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>
import mimic.learners.cli;

namespace cli = mimic::learners::cli;

TEST(Json, NumbersHaveSeventeenSignificantDigitsAndRoundTrip) {
  EXPECT_EQ(cli::json_number(0.1), "0.10000000000000001");
  EXPECT_EQ(cli::json_number(1.0), "1");
  EXPECT_EQ(cli::json_number(-0.0), "-0");
  const std::vector<double> values = {0.1,
                                      1.0 / 3.0,
                                      -2.5e-300,
                                      6.02214076e23,
                                      3.141592653589793,
                                      std::nextafter(1.0, 2.0),
                                      std::numeric_limits<double>::denorm_min()};
  for (const double v : values) {
    const std::string s = cli::json_number(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
  }
}

TEST(Json, NonFiniteBecomesNull) {
  EXPECT_EQ(cli::json_number(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(cli::json_number(-std::numeric_limits<double>::infinity()), "null");
}

TEST(Json, StringsAreEscaped) { EXPECT_EQ(cli::json_string("a\"b\\c\nd\x01"), "\"a\\\"b\\\\c\\nd\\u0001\""); }

TEST(Json, LineKeepsFieldOrder) {
  const std::vector<double> xs = {1.5, -2.0};
  const std::string line = cli::JsonLine()
                               .field_bool("ok", true)
                               .field_int("n", -3)
                               .field_array("xs", xs)
                               .field_raw("info", cli::JsonLine().field_bool("success", false).str())
                               .str();
  EXPECT_EQ(line, "{\"ok\":true,\"n\":-3,\"xs\":[1.5,-2],\"info\":{\"success\":false}}");
}
