#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <vector>
import mimic.core;

namespace {

struct Counts {
  std::vector<std::atomic<int>> hits;
  std::atomic<int> calls{0};
  explicit Counts(int n = 4) : hits(n) {}
};

void count(void* ctx, int begin, int end) {
  auto& c = *static_cast<Counts*>(ctx);
  c.calls.fetch_add(1);
  for (int i = begin; i < end; ++i) c.hits[i].fetch_add(1);
}

TEST(Threads, EveryIndexRunsOnceForAnyThreadCount) {
  for (int t : {1, 2, 3, 5}) {
    mimic::core::set_threads(t);
    EXPECT_EQ(mimic::core::threads(), t);
    for (int n : {1, 2, 3, 7, 64, 1000}) {
      Counts c(n);
      mimic::core::parallel_for(n, 1, &count, &c);
      for (int i = 0; i < n; ++i) ASSERT_EQ(c.hits[i].load(), 1) << "t=" << t << " n=" << n << " i=" << i;
      EXPECT_LE(c.calls.load(), t);
    }
  }
  mimic::core::set_threads(1);
}

TEST(Threads, GrainKeepsSmallRangesOnOneThread) {
  mimic::core::set_threads(3);
  Counts c(10);
  mimic::core::parallel_for(10, 8, &count, &c);  // 10 / 8 → one part
  EXPECT_EQ(c.calls.load(), 1);
  mimic::core::set_threads(1);
}

void nested(void* ctx, int begin, int end) {
  for (int i = begin; i < end; ++i) mimic::core::parallel_for(4, 1, &count, static_cast<Counts*>(ctx) + i);
}

TEST(Threads, NestedCallsRunInline) {
  mimic::core::set_threads(2);
  const auto inner = std::make_unique<Counts[]>(6);  // atomics do not move: a fixed array of 6 x 4 counters
  mimic::core::parallel_for(6, 1, &nested, inner.get());
  for (int i = 0; i < 6; ++i)
    for (auto& h : inner[i].hits) EXPECT_EQ(h.load(), 1);
  mimic::core::set_threads(1);
}

TEST(ThreadsDeathTest, RejectsAZeroThreadCount) { EXPECT_DEATH(mimic::core::set_threads(0), "thread count"); }

}  // namespace
