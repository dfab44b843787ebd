// ParallelFor: runs fn(i) for i in [begin, end) on up to num_threads threads (the calling
// thread included). With num_threads <= 1 it runs inline, in order.
#pragma once

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace sdslam {

template <typename Fn>
void ParallelFor(int begin, int end, int num_threads, Fn&& fn) {
  const int n = end - begin;
  if (n <= 0) return;
  num_threads = std::min(num_threads, n);
  if (num_threads <= 1) {
    for (int i = begin; i < end; ++i) fn(i);
    return;
  }
  std::atomic<int> next{begin};
  auto worker = [&]() {
    for (int i = next++; i < end; i = next++) fn(i);
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < num_threads; ++t) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
}

}  // namespace sdslam
