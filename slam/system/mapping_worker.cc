#include "slam/system/mapping_worker.h"

#include <utility>

namespace sdslam {

MappingWorker::MappingWorker(const MappingOptions& options, bool threaded)
    : options_(options), threaded_(threaded) {
  if (threaded_) thread_ = std::thread([this] { Loop(); });
}

MappingWorker::~MappingWorker() { Stop(); }

bool MappingWorker::Submit(MappingJob job) {
  if (!threaded_) {
    done_ = RunMappingJob(job, options_);
    return true;
  }
  std::lock_guard<std::mutex> lock(mu_);
  if (busy_ || job_ || stop_) return false;
  job_ = std::move(job);
  cv_.notify_one();
  return true;
}

std::optional<MappingResult> MappingWorker::Take() {
  std::lock_guard<std::mutex> lock(mu_);
  std::optional<MappingResult> r;
  r.swap(done_);
  return r;
}

void MappingWorker::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    cv_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

void MappingWorker::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [&] { return stop_ || job_.has_value(); });
    if (stop_) return;
    MappingJob job = std::move(*job_);
    job_.reset();
    busy_ = true;
    lock.unlock();
    MappingResult r = RunMappingJob(job, options_);
    lock.lock();
    busy_ = false;
    done_ = std::move(r);
  }
}

}  // namespace sdslam
