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

// Both functions run once per call, asleep or polling; a polling helper takes `there` on
// its own thread; one asleep is woken by the call (or the caller stands in for it).
TEST(PairRunner, RunsBothOnceAwakeOrAsleepAndTheHelperTakesItsShare) {
  PairRunner runner;
  for (const bool polling : {false, true, false}) {
    if (polling) runner.Begin();
    std::atomic<int> a{0}, b{0};
    for (int call = 0; call < 2000; ++call) {
      runner.Run([&] { ++a; }, [&] { ++b; });
      ASSERT_EQ(a, call + 1);
      ASSERT_EQ(b, call + 1);
    }
    // With a `here` that waits (up to 2 s) for `there` to start, the helper (polling, or
    // woken by the call) runs `there`; the wait leaves a loaded machine time to schedule it.
    bool helper_ran = false;
    for (int call = 0; call < 5 && !helper_ran; ++call) {
      std::atomic<bool> started{false};
      std::thread::id who;
      runner.Run(
          [&] {
            const auto t0 = std::chrono::steady_clock::now();
            while (!started && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2))
              std::this_thread::yield();
          },
          [&] {
            who = std::this_thread::get_id();
            started = true;
          });
      helper_ran = who != std::this_thread::get_id();
    }
    EXPECT_TRUE(helper_ran) << "the helper never ran `there`"
                            << (polling ? " (polling)" : " (asleep)");
    if (polling) runner.End();
  }
}

TEST(PairRunner, EachCallingThreadHasItsOwnHelper) {
  std::atomic<long> sum{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 3; ++c)
    callers.emplace_back([&] {
      const PairScope polls;
      for (int call = 0; call < 500; ++call) RunPair([&] { sum += 1; }, [&] { sum += 2; });
    });
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(sum, 3L * 500 * 3);
}

}  // namespace
}  // namespace sdslam
