// Generated sequences shared by the test processes of one build (ctest runs every test in its
// own process, and many of them start from the same sequence). The first process that needs one
// makes it under a lock, in a folder of its own renamed into place when complete; the others
// wait for the lock and reuse it. The key includes the modification time of the program that
// generates (the test binary for in-process generation, sdslam for the command line), so a
// rebuilt generator never meets an old sequence; ctest empties the cache at the start of every
// run (the test_cache fixture in tests/CMakeLists.txt). Tests must not modify what they get.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

namespace sdslam::testing {

inline std::string ProgramStamp(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return "0";
  return std::to_string(static_cast<long long>(st.st_mtim.tv_sec)) + "." +
         std::to_string(static_cast<long long>(st.st_mtim.tv_nsec));
}

// The folder of sequence `name`, made by `make(folder)` (true on success) if it is not there.
// `generator` is the program whose output it is. Empty when `make` failed.
inline std::string CachedSequence(const std::string& name, const std::string& generator,
                                  const std::function<bool(const std::string&)>& make) {
  namespace fs = std::filesystem;
  const std::string root = SDSLAM_TEST_CACHE_DIR;
  std::error_code ec;
  fs::create_directories(root, ec);
  const std::string dir = root + "/" + name + "-" + ProgramStamp(generator);
  const int fd = open((dir + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return "";
  while (flock(fd, LOCK_EX) != 0) {
  }
  std::string result = dir;
  if (!fs::exists(dir)) {
    const std::string tmp = dir + ".making-" + std::to_string(getpid());
    fs::remove_all(tmp, ec);
    if (make(tmp))
      fs::rename(tmp, dir, ec);
    else
      ec = std::make_error_code(std::errc::io_error);
    if (ec) {
      fs::remove_all(tmp, ec);
      result.clear();
    }
  }
  close(fd);
  return result;
}

inline std::string CachedSequence(const std::string& name,
                                  const std::function<bool(const std::string&)>& make) {
  std::error_code ec;  // the running test binary generates
  return CachedSequence(name, std::filesystem::read_symlink("/proc/self/exe", ec).string(), make);
}

}  // namespace sdslam::testing
