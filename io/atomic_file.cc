#include "io/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sdslam {

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    std::remove(tmp_path_.c_str());
  }
}

Status AtomicFile::Open(const std::string& path) {
  path_ = path;
  tmp_path_ = path + ".tmp";
  file_ = std::fopen(tmp_path_.c_str(), "wb");
  if (!file_) return Status::Error(path + ": cannot write (" + std::strerror(errno) + ")");
  write_failed_ = false;
  return Status::Ok();
}

void AtomicFile::Write(std::string_view data) {
  if (!file_ || data.empty()) return;
  if (std::fwrite(data.data(), 1, data.size(), file_) != data.size()) write_failed_ = true;
}

Status AtomicFile::Commit() {
  if (!file_) return Status::Error(path_ + ": not open");
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (write_failed_ || close_failed) {
    std::remove(tmp_path_.c_str());
    return Status::Error(path_ + ": write failed (disk full?)");
  }
  return CommitTempFile(tmp_path_, path_);
}

Status WriteFileAtomic(const std::string& path, std::string_view data) {
  AtomicFile f;
  SDSLAM_RETURN_IF_ERROR(f.Open(path));
  f.Write(data);
  return f.Commit();
}

Status CommitTempFile(const std::string& tmp_path, const std::string& path) {
  if (std::rename(tmp_path.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp_path.c_str());
    return Status::Error(path + ": cannot rename from " + tmp_path + " (" + why + ")");
  }
  return Status::Ok();
}

Status MakeDirectories(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Error(dir + ": cannot create folder (" + ec.message() + ")");
  if (!std::filesystem::is_directory(dir, ec))
    return Status::Error(dir + ": exists and is not a folder");
  return Status::Ok();
}

Status ReadFileToString(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return Status::Ok();
}

}  // namespace sdslam
