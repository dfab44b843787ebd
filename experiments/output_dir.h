// StagedOutputDir: an output folder written completely or not at all, by one process at a time.
//
// Begin() takes an exclusive lock on "<dir>.lock" (flock; a second writer to the same folder fails
// at once), checks that <dir> may be replaced (missing, empty, or an earlier output of the same
// kind holding only what sdslam writes there) and creates a staging folder of its own,
// "<dir>.partial-<pid>-<random>". Commit() swaps the staging folder with <dir> in one atomic
// rename (RENAME_EXCHANGE) and removes the old content, so a kill at any moment leaves <dir>
// absent, the old complete folder or the new complete one. Only folders this object created are
// ever removed; a folder of the user's with a colliding name is left alone.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace sdslam {

// How an output of one kind is recognised when it is to be replaced.
struct OutputKind {
  std::string marker_file;  // a file every output of this kind holds ...
  std::string marker_text;  // ... and a text that file contains
  // Top-level names other commands add to this kind of folder later (e.g. `sdslam evaluate`'s
  // metrics.json in a run folder); anything else not written by sdslam makes Begin() refuse.
  std::vector<std::string> added_later;
};

// The kinds of folder sdslam writes (markers as docs/formats.md describes them).
OutputKind RunFolderKind();       // sdslam run / sft: run.yaml; evaluate and report add files
OutputKind SequenceFolderKind();  // sdslam simulate: sequence.yaml
// Folders whose only marker is metrics.json: `"written_by": "sdslam COMMAND"` in it.
OutputKind MetricsFolderKind(const std::string& command);
std::string WrittenByText(const std::string& command);

// The file in every committed folder that lists its top-level entries (one per line).
inline constexpr const char* kManifestFile = ".sdslam_manifest";

class StagedOutputDir {
 public:
  StagedOutputDir() = default;
  ~StagedOutputDir();
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  Status Begin(const std::string& dir, const OutputKind& kind);
  Status Begin(const std::string& dir, const std::string& marker_file,
               const std::string& marker_text) {
    return Begin(dir, OutputKind{marker_file, marker_text, {}});
  }
  const std::string& staging_dir() const { return staging_; }
  Status Commit();
  void Abort();  // removes the staging folder and releases the lock

 private:
  void Release();
  std::string dir_, staging_, lock_path_;
  OutputKind kind_;
  int lock_fd_ = -1;
  bool created_lock_ = false, active_ = false;
};

}  // namespace sdslam
