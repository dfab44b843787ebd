// The pool behind the tracking steps' threads: every index runs exactly once per call, on the
// workers and the caller, call after call on the same workers, from several calling threads.
#include "core/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

namespace sdslam {
namespace {

TEST(ThreadPool, EveryIndexRunsOnceAndTheWorkersShareTheLoop) {
  for (const int threads : {1, 2, 3, 8}) {
    for (int call = 0; call < 50; ++call) {
      const int n = 1 + call * 37;
      std::vector<std::atomic<int>> runs(n);
      PooledParallelFor(0, n, threads, [&](int i) { ++runs[i]; });
      for (int i = 0; i < n; ++i) ASSERT_EQ(runs[i], 1) << i << " of " << n << ", " << threads;
    }
  }
  // A loop long enough for the worker to join in: more than one thread runs it.
  std::mutex m;
  std::set<std::thread::id> ids;
  PooledParallelFor(0, 2000, 2, [&](int) {
    std::this_thread::sleep_for(std::chrono::microseconds(20));
    std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(ids.size(), 2u);
  PooledParallelFor(5, 5, 2, [&](int) { ADD_FAILURE() << "an empty range runs nothing"; });
}

TEST(ThreadPool, EachCallingThreadHasItsOwnWorkers) {
  std::atomic<long> sum{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 3; ++c)
    callers.emplace_back([&] {
      for (int call = 0; call < 100; ++call) PooledParallelFor(0, 100, 2, [&](int i) { sum += i; });
    });
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(sum, 3L * 100 * (99 * 100 / 2));
}

}  // namespace
}  // namespace sdslam
