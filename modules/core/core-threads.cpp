module;
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>
module mimic.core;

// A minimal pool: one job at a time, published under a mutex with a generation counter; each
// worker runs its fixed slice and counts itself done. The split depends only on (n, grain, the
// thread count), and a slice's result only on its indices, so N changes speed, never bits.

namespace mimic::core {
namespace {

struct Job {
  RangeTask task = nullptr;
  void* ctx = nullptr;
  int n = 0, parts = 0;
};

class Pool {
 public:
  ~Pool() { resize(1); }

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  void resize(int n) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
      ++generation_;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
    workers_.clear();
    stop_ = false;
    job_ = Job{};
    // A new worker must not take the last (finished) job for a new one: it starts from this generation.
    const unsigned long long now = generation_;
    for (int t = 1; t < n; ++t) workers_.emplace_back([this, t, now] { loop(t, now); });
  }

  void run(const Job& job) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      job_ = job;
      pending_ = job.parts - 1;
      ++generation_;
    }
    wake_.notify_all();
    slice(job, 0);
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }

 private:
  static void slice(const Job& job, int t) {
    const int begin = static_cast<int>(static_cast<long long>(job.n) * t / job.parts);
    const int end = static_cast<int>(static_cast<long long>(job.n) * (t + 1) / job.parts);
    if (begin < end) job.task(job.ctx, begin, end);
  }

  void loop(int t, unsigned long long seen) {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mu_);
        wake_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        if (stop_) return;
        job = job_;
      }
      if (t >= job.parts) continue;
      inside_ = true;
      slice(job, t);
      inside_ = false;
      std::lock_guard<std::mutex> lock(mu_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  Job job_;
  int pending_ = 0;
  unsigned long long generation_ = 0;
  bool stop_ = false;

 public:
  static thread_local bool inside_;  // true on a worker while it runs a slice, and on the caller
};
thread_local bool Pool::inside_ = false;

Pool& pool() {
  static Pool p;
  return p;
}
std::mutex g_run_mu;  // one parallel_for at a time across caller threads

}  // namespace

void set_threads(int n) {
  if (n < 1 || n > 256) fail("set_threads: thread count must be in [1, 256], got " + std::to_string(n));
  std::lock_guard<std::mutex> lock(g_run_mu);
  if (pool().size() != n) pool().resize(n);
}

int threads() { return pool().size(); }

void parallel_for(int n, int grain, RangeTask task, void* ctx) {
  if (n <= 0) return;
  const int parts = std::min(threads(), std::max(1, n / std::max(1, grain)));
  if (parts <= 1 || Pool::inside_) {
    task(ctx, 0, n);
    return;
  }
  std::lock_guard<std::mutex> lock(g_run_mu);
  Pool::inside_ = true;
  pool().run(Job{task, ctx, n, parts});
  Pool::inside_ = false;
}

}  // namespace mimic::core
