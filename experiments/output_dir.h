// StagedOutputDir: an output folder written completely or not at all. Work goes into
// "<dir>.partial"; Commit() replaces <dir> (only if it is empty or was written by this tool,
// recognised by a marker file and text) and renames the staging folder onto it.
#pragma once

#include <string>

#include "core/status.h"

namespace sdslam {

class StagedOutputDir {
 public:
  ~StagedOutputDir();
  // marker_file/marker_text: how a previous output of the same kind is recognised.
  Status Begin(const std::string& dir, const std::string& marker_file,
               const std::string& marker_text);
  const std::string& staging_dir() const { return staging_; }
  Status Commit();
  void Abort();

 private:
  std::string dir_, staging_, marker_file_, marker_text_;
  bool active_ = false;
};

}  // namespace sdslam
