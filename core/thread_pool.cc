#include "core/thread_pool.h"

#include <algorithm>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace sdslam {

namespace {
// A polling loop's pause: lets the core's other work (and the bus) breathe.
inline void Relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}
}  // namespace

ThreadPool::ThreadPool(int workers) {
  for (int t = 0; t < workers; ++t) threads_.emplace_back([this] { Work(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void ThreadPool::Drain() {
  for (int i = next_++; i < end_; i = next_++) (*fn_)(i);
}

void ThreadPool::Work() {
  long seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    Drain();
    std::lock_guard<std::mutex> lock(mutex_);
    if (--busy_ == 0) done_.notify_one();
  }
}

void ThreadPool::Run(int begin, int end, const std::function<void(int)>& fn) {
  if (end <= begin) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = &fn;
    next_ = begin;
    end_ = end;
    busy_ = workers();
    ++generation_;
  }
  start_.notify_all();
  Drain();
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return busy_ == 0; });
  fn_ = nullptr;
}

void PooledParallelFor(int begin, int end, int num_threads, const std::function<void(int)>& fn) {
  num_threads = std::min(num_threads, end - begin);
  if (num_threads <= 1) {
    for (int i = begin; i < end; ++i) fn(i);
    return;
  }
  thread_local std::unique_ptr<ThreadPool> pool;
  if (!pool || pool->workers() != num_threads - 1)
    pool = std::make_unique<ThreadPool>(num_threads - 1);
  pool->Run(begin, end, fn);
}

PairRunner::PairRunner() : thread_([this] { Work(); }) {}

PairRunner::~PairRunner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void PairRunner::Begin() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    active_ = true;
  }
  wake_.notify_one();
}

void PairRunner::End() { active_.store(false, std::memory_order_release); }

void PairRunner::Work() {
  for (;;) {
    // Claimed by exchange: the caller takes the job back when the helper has not started it.
    const std::function<void()>* job = job_.exchange(nullptr, std::memory_order_acq_rel);
    if (job) {
      (*job)();
      done_.store(true, std::memory_order_release);
      continue;
    }
    if (stop_.load(std::memory_order_acquire)) return;
    if (active_.load(std::memory_order_acquire)) {
      std::this_thread::yield();
      continue;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock,
               [&] { return stop_ || active_ || job_.load(std::memory_order_acquire) != nullptr; });
  }
}

void PairRunner::Run(const std::function<void()>& here, const std::function<void()>& there) {
  done_.store(false, std::memory_order_relaxed);
  job_.store(&there, std::memory_order_release);
  if (!active_.load(std::memory_order_relaxed)) {
    { std::lock_guard<std::mutex> lock(mutex_); }  // the sleeping helper sees the job or the notify
    wake_.notify_one();
  }
  here();
  // Not started yet (the helper asleep, or without a core): run it here, as one thread would.
  const std::function<void()>* job = &there;
  if (job_.compare_exchange_strong(job, nullptr, std::memory_order_acq_rel)) {
    there();
    return;
  }
  // Started: it finishes soon, unless the helper lost its core; then give ours up.
  for (int spins = 0; !done_.load(std::memory_order_acquire); ++spins)
    if (spins < 4096)
      Relax();
    else
      std::this_thread::yield();
}

namespace {
PairRunner& ThreadPairRunner() {
  thread_local std::unique_ptr<PairRunner> runner;
  if (!runner) runner = std::make_unique<PairRunner>();
  return *runner;
}
}  // namespace

void RunPair(const std::function<void()>& here, const std::function<void()>& there) {
  ThreadPairRunner().Run(here, there);
}

PairScope::PairScope(bool enabled) {
  if (!enabled) return;
  runner_ = &ThreadPairRunner();
  runner_->Begin();
}

PairScope::~PairScope() {
  if (runner_) runner_->End();
}

}  // namespace sdslam
