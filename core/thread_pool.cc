#include "core/thread_pool.h"

#include <algorithm>

namespace sdslam {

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

}  // namespace sdslam
