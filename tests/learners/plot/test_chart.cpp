#include <gtest/gtest.h>

#include "png_probe.h"

#include <unistd.h>
#include <filesystem>
#include <string>
import mimic.core;
import mimic.learners.plot;

namespace plot = mimic::learners::plot;

namespace {

// tab10 blue and orange (palette entries 0 and 1), as 0..255.
constexpr int kBlue[3] = {31, 119, 180};
constexpr int kOrange[3] = {255, 127, 14};

std::string scratch(const std::string& name) { return (png_probe::scratch_root() / name).string(); }

plot::Figure flat_line(double y, int color = 0) {
  plot::Chart c;
  c.title = "flat";
  c.x_label = "x";
  c.y_label = "y";
  c.y_min = 0.0;
  c.y_max = 1.0;
  plot::Series s;
  s.x = {0, 1, 2, 3};
  s.y = {y, y, y, y};
  s.color = color;
  c.series.push_back(s);
  plot::Figure f;
  f.panels.push_back(c);
  return f;
}

}  // namespace

TEST(Chart, WritesAPngOfTheFigureSize) {
  const auto path = scratch("size.png");
  plot::Figure f = flat_line(0.5);
  f.panels.push_back(f.panels[0]);
  ASSERT_TRUE(plot::write_png(path, f));
  const auto img = png_probe::load(path);
  EXPECT_EQ(img.width, 2 * f.panel_width);
  EXPECT_EQ(img.height, f.panel_height);
}

TEST(Chart, AHigherValueIsDrawnHigher) {
  const auto low = scratch("low.png"), high = scratch("high.png");
  ASSERT_TRUE(plot::write_png(low, flat_line(0.25)));
  ASSERT_TRUE(plot::write_png(high, flat_line(0.75)));
  const auto a = png_probe::load(low), b = png_probe::load(high);
  ASSERT_EQ(a.width, b.width);
  const int x = a.width / 2;
  const auto ra = png_probe::rows_with(a, x, kBlue[0], kBlue[1], kBlue[2]);
  const auto rb = png_probe::rows_with(b, x, kBlue[0], kBlue[1], kBlue[2]);
  ASSERT_FALSE(ra.empty());
  ASSERT_FALSE(rb.empty());
  EXPECT_LT(ra.size(), 6u);  // a thin line, not a filled area
  EXPECT_GT(ra.front(), rb.back());
  // y = 0.75 sits about half the plot height above y = 0.25; both inside the image.
  EXPECT_GT(ra.front() - rb.front(), a.height / 4);
}

TEST(Chart, SeriesColoursComeFromThePalette) {
  const auto path = scratch("colours.png");
  plot::Figure f = flat_line(0.3, 0);
  plot::Series s2;
  s2.x = {0, 3};
  s2.y = {0.8, 0.8};
  s2.label = "second";
  f.panels[0].series.push_back(s2);
  ASSERT_TRUE(plot::write_png(path, f));
  const auto img = png_probe::load(path);
  EXPECT_GT(png_probe::count(img, kBlue[0], kBlue[1], kBlue[2]), 200);
  EXPECT_GT(png_probe::count(img, kOrange[0], kOrange[1], kOrange[2]), 200);
}

TEST(Chart, CaptionAddsHeightAndWraps) {
  const auto a = scratch("nocap.png"), b = scratch("cap.png");
  plot::Figure f = flat_line(0.5);
  ASSERT_TRUE(plot::write_png(a, f));
  f.caption =
      "Success rate against the number of expert episodes on reacher-v4; mean over five seeds with a 95 % "
      "Student-t interval; each seed evaluated on 100 episodes with the course protocol, and this caption "
      "is long enough to need a second line.";
  ASSERT_TRUE(plot::write_png(b, f));
  const auto ia = png_probe::load(a), ib = png_probe::load(b);
  EXPECT_GT(ib.height, ia.height + 30);  // at least two caption lines
}

TEST(Chart, ErrorBarsAndLogAxes) {
  const auto path = scratch("bars.png");
  plot::Chart c;
  c.x_log = true;
  plot::Series s;
  s.x = {1e-4, 1e-3, 1e-2};
  s.y = {0.2, 0.5, 0.9};
  s.y_low = {0.1, 0.4, 0.8};
  s.y_high = {0.3, 0.6, 1.0};
  s.marker = plot::Marker::square;
  c.series.push_back(s);
  plot::Figure f;
  f.panels.push_back(c);
  ASSERT_TRUE(plot::write_png(path, f));
  // A non-positive x on a log axis is bad input, and nothing is written.
  f.panels[0].series[0].x[0] = 0.0;
  const auto bad = scratch("bad.png");
  auto r = plot::write_png(bad, f);
  ASSERT_FALSE(r);
  EXPECT_FALSE(std::filesystem::exists(bad));
  plot::Chart ly;
  ly.y_log = true;
  plot::Series l;
  l.x = {0, 1, 2};
  l.y = {1.0, 0.01, -1.0};  // the non-positive value is a gap, not an error
  ly.series.push_back(l);
  plot::Figure g;
  g.panels.push_back(ly);
  EXPECT_TRUE(plot::write_png(scratch("logy.png"), g));
}

TEST(Chart, EmptyFigureAndUnwritablePathAreErrors) {
  EXPECT_FALSE(plot::write_png(scratch("empty.png"), plot::Figure{}));
  auto r = plot::write_png("/nonexistent-dir/x.png", flat_line(0.5));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().describe().find("/nonexistent-dir/x.png"), std::string::npos);
  // A chart with no data still renders (an empty axis with a note).
  plot::Figure f;
  f.panels.emplace_back();
  EXPECT_TRUE(plot::write_png(scratch("nodata.png"), f));
}
