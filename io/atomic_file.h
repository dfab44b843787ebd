// Files written completely or not at all: data goes to "<path>.tmp" and is renamed onto
// <path> by Commit(). A writer destroyed without Commit() removes its temporary file.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

#include "core/status.h"

namespace sdslam {

class AtomicFile {
 public:
  AtomicFile() = default;
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  Status Open(const std::string& path);
  void Write(std::string_view data);
  Status Commit();  // flushes, closes and renames; reports any earlier write error
  bool is_open() const { return file_ != nullptr; }
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_path_;
  std::FILE* file_ = nullptr;
  bool write_failed_ = false;
};

// Writes `data` to `path` atomically.
Status WriteFileAtomic(const std::string& path, std::string_view data);
// Renames a finished temporary file onto `path` (used for files other libraries write).
Status CommitTempFile(const std::string& tmp_path, const std::string& path);
// Creates `dir` and its parents; fails with a message naming the folder.
Status MakeDirectories(const std::string& dir);
// Reads a whole file; fails with a message naming it.
Status ReadFileToString(const std::string& path, std::string* out);

}  // namespace sdslam
