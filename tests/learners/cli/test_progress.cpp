// Training progress on stderr (mimic.learners.cli:progress): the plain lines written when stderr is
// a file or pipe, the throttled in-place bar on a terminal, and the style choice. A fake clock
// makes rate and ETA exact; no assertion depends on real time.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>
import mimic.core;
import mimic.learners.cli;

namespace cli = mimic::learners::cli;

namespace {

// A memory stream whose text can be read back after each write.
struct Capture {
  char* buf = nullptr;
  std::size_t size = 0;
  std::FILE* f = open_memstream(&buf, &size);
  ~Capture() {
    std::fclose(f);
    std::free(buf);
  }
  std::string text() {
    std::fflush(f);
    return std::string(buf, size);
  }
};

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\n') {
      out.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  return out;
}

}  // namespace

TEST(Progress, PlainLinesEveryTenthWithRateAndEta) {
  Capture cap;
  double t = 100.0;
  {
    cli::Progress p(cap.f, cli::ProgressStyle::plain, "bc: epoch", "steps", 20, [&] { return t; });
    for (int e = 1; e <= 20; ++e) {
      t += 0.5;  // 0.5 s per epoch, 7 steps per epoch
      p.update(e, 7LL * e);
    }
  }
  const auto lines = lines_of(cap.text());
  ASSERT_EQ(lines.size(), 10u) << cap.text();  // one per tenth: epochs 2, 4, ..., 20
  EXPECT_EQ(lines[0], "bc: epoch 2/20, 14 steps, 14.0 steps/s, 1.0s elapsed, ETA 9.0s");
  EXPECT_EQ(lines[4], "bc: epoch 10/20, 70 steps, 14.0 steps/s, 5.0s elapsed, ETA 5.0s");
  EXPECT_EQ(lines[9], "bc: epoch 20/20, 140 steps, 14.0 steps/s, 10.0s elapsed, ETA 0.0s");
  EXPECT_EQ(cap.text().find('\r'), std::string::npos);
  EXPECT_EQ(cap.text().find('\x1b'), std::string::npos);
}

TEST(Progress, PlainShortRunPrintsEveryUnitWithExtraAndFraction) {
  Capture cap;
  double t = 0.0;
  cli::Progress p(cap.f, cli::ProgressStyle::plain, "dagger: round", "steps", 4, [&] { return t; });
  t = 60.0;
  // A quarter of the rounds but a tenth of the work (later rounds train on more data): ETA 9 minutes.
  p.update(1, 2800, 0.1, "750 samples");
  t = 200.0;
  p.update(2, 12000, -1.0, "1250 samples");
  const auto lines = lines_of(cap.text());
  ASSERT_EQ(lines.size(), 2u) << cap.text();
  EXPECT_EQ(lines[0], "dagger: round 1/4, 750 samples, 2800 steps, 46.7 steps/s, 1m00s elapsed, ETA 9m00s");
  EXPECT_EQ(lines[1], "dagger: round 2/4, 1250 samples, 12000 steps, 60.0 steps/s, 3m20s elapsed, ETA 3m20s");
  EXPECT_EQ(p.writes(), 2);
}

TEST(Progress, BarRedrawsInPlaceThrottledAndEndsWithNewline) {
  Capture cap;
  double t = 0.0;
  {
    cli::Progress p(cap.f, cli::ProgressStyle::bar, "reinforce: iteration", "it", 100, [&] { return t; });
    for (int i = 1; i <= 100; ++i) {
      t += 0.01;  // 100 updates in 1 s: at most one redraw per 0.1 s, plus the last
      p.update(i, i);
    }
    EXPECT_LE(p.writes(), 12);
    EXPECT_GE(p.writes(), 9);
    p.clear();  // another line may now be printed
    p.update(100, 100);
  }
  const std::string s = cap.text();
  EXPECT_EQ(s.front(), '\r');
  EXPECT_EQ(s.back(), '\n');
  EXPECT_EQ(lines_of(s).size(), 1u);                 // one terminal line, redrawn
  EXPECT_NE(s.find("\r\x1b[K"), std::string::npos);  // clear()
  EXPECT_NE(s.find("[########################] 100% reinforce: iteration 100/100, 100 it, 100 it/s"), std::string::npos)
      << s;
  EXPECT_NE(s.find("\r[------------------------]   1% reinforce: iteration 1/100, 1 it, 100 it/s"), std::string::npos)
      << s;
}

TEST(Progress, OffWritesNothingAndStylesParse) {
  Capture cap;
  {
    cli::Progress p(cap.f, cli::ProgressStyle::off, "bc: epoch", "steps", 3);
    for (int e = 1; e <= 3; ++e) p.update(e, e);
  }
  EXPECT_TRUE(cap.text().empty());
  EXPECT_EQ(*cli::parse_progress_style("plain", nullptr), cli::ProgressStyle::plain);
  EXPECT_EQ(*cli::parse_progress_style("bar", nullptr), cli::ProgressStyle::bar);
  // A memory stream is no terminal.
  EXPECT_EQ(*cli::parse_progress_style("auto", cap.f), cli::ProgressStyle::plain);
  auto bad = cli::parse_progress_style("fancy", nullptr);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().describe(), "unknown progress style 'fancy'; valid: auto, bar, plain, off");
}

TEST(Progress, Durations) {
  EXPECT_EQ(cli::format_duration(4.25), "4.2s");
  EXPECT_EQ(cli::format_duration(187), "3m07s");
  EXPECT_EQ(cli::format_duration(3725), "1h02m");
  EXPECT_EQ(cli::format_duration(-1), "?");
}

TEST(Progress, DaggerWorkFractionFollowsTheBatchCounts) {
  // The 571 handout loop: 5 x 50 demonstration samples, +10 x 50 a round, 400 epochs of batches of 32:
  // 7, 23, 39, 54, 70, 85, 101, 117, 132, 148 batches per epoch, 310,400 steps in all.
  EXPECT_DOUBLE_EQ(cli::dagger_work_fraction(2800, 1, 10, 400, 32, 250, 750), 2800.0 / 310400.0);
  EXPECT_DOUBLE_EQ(cli::dagger_work_fraction(12000, 2, 10, 400, 32, 250, 1250), 12000.0 / 310400.0);
  EXPECT_EQ(cli::dagger_work_fraction(310400, 10, 10, 400, 32, 250, 5250), 1.0);
  EXPECT_LT(cli::dagger_work_fraction(0, 0, 10, 400, 32, 250, 250), 0.0);  // nothing measured: rounds decide
}
