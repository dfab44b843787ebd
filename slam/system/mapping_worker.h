// The mapping stage's runner (paper Fig. 2): one job at a time, in its own thread or, in
// sequential mode, inline at submission (deterministic). A keyframe that arrives while a job
// runs is not queued: the caller is told, and the next template keyframe will carry a fresher
// map. Results wait until the tracking thread takes them at the start of a frame.
#pragma once

#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "slam/system/mapper.h"

namespace sdslam {

class MappingWorker {
 public:
  MappingWorker(const MappingOptions& options, bool threaded);
  ~MappingWorker();
  MappingWorker(const MappingWorker&) = delete;
  MappingWorker& operator=(const MappingWorker&) = delete;

  // False when a job is still running or waiting (the job is dropped). Sequential: runs it now.
  bool Submit(MappingJob job);
  // The finished job's result, once.
  std::optional<MappingResult> Take();
  // Ends the thread after the running job (a waiting one is dropped). Idempotent.
  void Stop();

 private:
  void Loop();
  const MappingOptions options_;
  const bool threaded_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::optional<MappingJob> job_;
  std::optional<MappingResult> done_;
  bool busy_ = false, stop_ = false;
  std::thread thread_;
};

}  // namespace sdslam
