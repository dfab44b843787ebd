// PooledParallelFor: ParallelFor (core/parallel_for.h) on workers that live as long as the
// calling thread, for loops that run every frame. With ParallelFor's threads started and
// ended on each call, the frame's next stage ran slower on this 2-core machine (step 2's solve
// 0.5 -> 1.0 ms in bench_system; why was not measured, docs/results.md); with the pool it did
// not.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace sdslam {

// Workers that wait for a loop, run their share of it with the calling thread, and wait again.
class ThreadPool {
 public:
  explicit ThreadPool(int workers);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int workers() const { return static_cast<int>(threads_.size()); }
  // fn(i) for i in [begin, end), on the workers and the calling thread; returns when all ran.
  void Run(int begin, int end, const std::function<void(int)>& fn);

 private:
  void Work();
  void Drain();

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* fn_ = nullptr;
  std::atomic<int> next_{0};
  int end_ = 0;
  long generation_ = 0;  // a new loop
  int busy_ = 0;         // workers still in the current loop
  bool stop_ = false;
};

// fn(i) for i in [begin, end) on up to `num_threads` threads (the calling thread included),
// in any order; with num_threads <= 1, or a single index, inline and in order. Each calling
// thread keeps its own pool, made at its first call with that many threads.
void PooledParallelFor(int begin, int end, int num_threads, const std::function<void(int)>& fn);

// Two functions at once: `here` on the calling thread, `there` on a helper thread. Between
// Begin() and End() the helper polls for work (yielding its core to any other runnable
// thread: against polling with a pause, two runs side by side took 0.82-0.90x the time and
// one alone no longer), so that the handoffs of a tight loop cost a cache line rather than a
// wake-up (about 60 us per handoff through ThreadPool's condition variables on this 2-core KVM
// machine, measured in bench_sft); otherwise it sleeps and each Run wakes it. When `here` is done
// and the helper has not started `there` (asleep, or without a core), the calling thread runs it
// itself: with more threads than cores it degrades to one thread's order, not to waiting. Run
// returns when both ran.
class PairRunner {
 public:
  PairRunner();
  ~PairRunner();
  PairRunner(const PairRunner&) = delete;
  PairRunner& operator=(const PairRunner&) = delete;
  void Begin();
  void End();
  void Run(const std::function<void()>& here, const std::function<void()>& there);

 private:
  void Work();
  std::atomic<const std::function<void()>*> job_{nullptr};
  std::atomic<bool> done_{false}, active_{false}, stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;  // last: started once the members above exist
};

// The calling thread's own runner (made at its first use): RunPair runs a pair on it, and a
// PairScope keeps its helper polling while it lives (`enabled` false: does nothing).
void RunPair(const std::function<void()>& here, const std::function<void()>& there);
class PairScope {
 public:
  explicit PairScope(bool enabled = true);
  ~PairScope();
  PairScope(const PairScope&) = delete;
  PairScope& operator=(const PairScope&) = delete;

 private:
  PairRunner* runner_ = nullptr;
};

}  // namespace sdslam
