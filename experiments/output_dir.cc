#include "experiments/output_dir.h"

#include <filesystem>

#include "io/atomic_file.h"

namespace sdslam {

namespace fs = std::filesystem;

namespace {
// True when `dir` may be replaced: missing, empty, or holding a marker file with the text.
Status CheckReplaceable(const std::string& dir, const std::string& marker_file,
                        const std::string& marker_text) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return Status::Ok();
  if (!fs::is_directory(dir, ec)) return Status::Error(dir + ": exists and is not a folder");
  if (fs::is_empty(dir, ec)) return Status::Ok();
  std::string text;
  if (ReadFileToString(dir + "/" + marker_file, &text).ok() &&
      text.find(marker_text) != std::string::npos)
    return Status::Ok();
  return Status::Error(dir + ": folder exists and was not written by sdslam (no " + marker_file +
                       "); refusing to replace it");
}
}  // namespace

StagedOutputDir::~StagedOutputDir() { Abort(); }

Status StagedOutputDir::Begin(const std::string& dir, const std::string& marker_file,
                              const std::string& marker_text) {
  dir_ = dir;
  while (!dir_.empty() && dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  marker_file_ = marker_file;
  marker_text_ = marker_text;
  SDSLAM_RETURN_IF_ERROR(CheckReplaceable(dir_, marker_file, marker_text));
  staging_ = dir_ + ".partial";
  std::error_code ec;
  fs::remove_all(staging_, ec);
  const fs::path parent = fs::path(dir_).parent_path();
  if (!parent.empty() && !fs::exists(parent, ec))
    SDSLAM_RETURN_IF_ERROR(MakeDirectories(parent.string()));
  SDSLAM_RETURN_IF_ERROR(MakeDirectories(staging_).WithContext("cannot write the output folder"));
  active_ = true;
  return Status::Ok();
}

Status StagedOutputDir::Commit() {
  if (!active_) return Status::Error("output folder was not started");
  SDSLAM_RETURN_IF_ERROR(CheckReplaceable(dir_, marker_file_, marker_text_));
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    fs::remove_all(dir_, ec);
    if (ec)
      return Status::Error(dir_ + ": cannot remove the previous output (" + ec.message() + ")");
  }
  fs::rename(staging_, dir_, ec);
  if (ec)
    return Status::Error(dir_ + ": cannot move the finished output into place (" + ec.message() +
                         ")");
  active_ = false;
  return Status::Ok();
}

void StagedOutputDir::Abort() {
  if (!active_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
  active_ = false;
}

}  // namespace sdslam
