#include "experiments/output_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>

#include "io/atomic_file.h"
#include "io/text_io.h"

namespace sdslam {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLockText = "sdslam output lock\n";

std::set<std::string> ReadManifest(const std::string& dir, bool* found) {
  std::set<std::string> names;
  std::string text;
  *found = ReadFileToString(dir + "/" + kManifestFile, &text).ok();
  if (*found)
    for (std::string_view line : SplitLines(text))
      if (!line.empty()) names.insert(std::string(line));
  return names;
}

// Whether `dir` may be replaced: missing, empty, or holding the kind's marker and nothing but
// what sdslam writes there (its manifest, the names added later, and `also_ours`).
Status CheckReplaceable(const std::string& dir, const OutputKind& kind,
                        const std::set<std::string>* also_ours) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return Status::Ok();
  if (!fs::is_directory(dir, ec)) return Status::Error(dir + ": exists and is not a folder");
  if (fs::is_empty(dir, ec)) return Status::Ok();
  std::string text;
  if (!ReadFileToString(dir + "/" + kind.marker_file, &text).ok() ||
      text.find(kind.marker_text) == std::string::npos)
    return Status::Error(dir + ": folder exists and was not written by sdslam (no " +
                         kind.marker_file + " of this kind); refusing to replace it");
  bool has_manifest = false;
  std::set<std::string> ours = ReadManifest(dir, &has_manifest);
  if (!has_manifest && !also_ours) return Status::Ok();  // checked again at Commit()
  if (also_ours) ours.insert(also_ours->begin(), also_ours->end());
  ours.insert(kManifestFile);
  ours.insert(kind.marker_file);
  ours.insert(kind.added_later.begin(), kind.added_later.end());
  std::vector<std::string> foreign;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!ours.count(name)) foreign.push_back(name + (e.is_directory() ? "/" : ""));
  }
  if (ec) return Status::Error(dir + ": cannot list the folder (" + ec.message() + ")");
  if (foreign.empty()) return Status::Ok();
  std::sort(foreign.begin(), foreign.end());
  std::string list;
  for (size_t i = 0; i < foreign.size() && i < 4; ++i) {
    if (i) list.append(", ");
    list.append(foreign[i]);
  }
  if (foreign.size() > 4) list += ", ...";
  return Status::Error(dir + ": holds " + std::to_string(foreign.size()) +
                       " entries sdslam did not write there (" + list +
                       "); refusing to replace it: move them out or choose another output folder");
}

std::string RandomHex() {
  std::random_device rd;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%08x%08x", rd(), rd());
  return buf;
}

// Swaps two paths atomically; falls back to two renames where the filesystem has no exchange.
bool ExchangePaths(const std::string& a, const std::string& b, std::string* why) {
#ifdef RENAME_EXCHANGE
  if (renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0) return true;
  if (errno != EINVAL && errno != ENOSYS) {
    *why = std::strerror(errno);
    return false;
  }
#endif
  const std::string aside = a + ".old";
  if (std::rename(b.c_str(), aside.c_str()) != 0 || std::rename(a.c_str(), b.c_str()) != 0 ||
      std::rename(aside.c_str(), a.c_str()) != 0) {
    *why = std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace

OutputKind RunFolderKind() {
  return {"run.yaml", "# sdslam run", {"metrics.json", "frames_eval.csv", "report.html"}};
}
OutputKind SequenceFolderKind() { return {"sequence.yaml", "# sdslam synthetic sequence", {}}; }
std::string WrittenByText(const std::string& command) { return "sdslam " + command; }
OutputKind MetricsFolderKind(const std::string& command) {
  return {"metrics.json", "\"written_by\": \"" + WrittenByText(command) + "\"", {}};
}

StagedOutputDir::~StagedOutputDir() { Abort(); }

Status StagedOutputDir::Begin(const std::string& dir, const OutputKind& kind) {
  Abort();
  dir_ = dir;
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  if (dir_.empty()) return Status::Error("the output folder name is empty");
  kind_ = kind;
  std::error_code ec;
  const fs::path parent = fs::path(dir_).parent_path();
  if (!parent.empty() && !fs::exists(parent, ec))
    SDSLAM_RETURN_IF_ERROR(MakeDirectories(parent.string()));

  // The lock: held from here to Commit()/Abort(). A lock file left by a killed process is reused
  // (the kernel released its lock); after locking, the path must still name the locked file.
  lock_path_ = dir_ + ".lock";
  for (int attempt = 0; attempt < 8 && lock_fd_ < 0; ++attempt) {
    int fd = open(lock_path_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    bool created = fd >= 0;
    if (fd < 0 && errno == EEXIST) fd = open(lock_path_.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
      if (errno == ENOENT) continue;  // removed between the two opens
      return Status::Error(lock_path_ + ": cannot create the lock file (" + std::strerror(errno) +
                           ")");
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      close(fd);
      return Status::Error(dir_ + ": another sdslam process is writing this folder (" + lock_path_ +
                           " is locked); wait for it or choose another output folder");
    }
    struct stat held {
    }, named{};
    if (fstat(fd, &held) != 0 || stat(lock_path_.c_str(), &named) != 0 ||
        held.st_ino != named.st_ino || held.st_dev != named.st_dev) {
      close(fd);  // unlinked by the previous holder after we opened it: try again
      continue;
    }
    if (created) {
      const ssize_t n = write(fd, kLockText, std::strlen(kLockText));
      (void)n;  // the text only marks the file as ours; the lock works without it
    }
    lock_fd_ = fd;
    created_lock_ = created;
  }
  if (lock_fd_ < 0) return Status::Error(lock_path_ + ": could not take the lock");

  Status st = CheckReplaceable(dir_, kind_, nullptr);
  if (!st.ok()) {
    Release();
    return st;
  }
  for (int attempt = 0; attempt < 16 && staging_.empty(); ++attempt) {
    const std::string name =
        dir_ + ".partial-" + std::to_string(static_cast<long>(getpid())) + "-" + RandomHex();
    if (fs::create_directory(name, ec))
      staging_ = name;  // false if it already existed
    else if (ec)
      break;
  }
  if (staging_.empty()) {
    Release();
    return Status::Error(dir_ + ": cannot create a staging folder beside it" +
                         (ec ? " (" + ec.message() + ")" : std::string()));
  }
  active_ = true;
  return Status::Ok();
}

Status StagedOutputDir::Commit() {
  if (!active_) return Status::Error("output folder was not started");
  std::set<std::string> written;
  std::error_code ec;
  std::string manifest;
  for (const auto& e : fs::directory_iterator(staging_, ec)) {
    const std::string name = e.path().filename().string();
    written.insert(name);
  }
  for (const auto& n : written) manifest += n + "\n";
  SDSLAM_RETURN_IF_ERROR(WriteFileAtomic(staging_ + "/" + kManifestFile, manifest));
  SDSLAM_RETURN_IF_ERROR(CheckReplaceable(dir_, kind_, &written));
  if (fs::exists(dir_, ec)) {
    std::string why;
    if (!ExchangePaths(staging_, dir_, &why))
      return Status::Error(dir_ + ": cannot move the finished output into place (" + why + ")");
    fs::remove_all(staging_, ec);  // now the previous output
    if (ec)
      std::fprintf(stderr, "sdslam: warning: could not remove the previous output %s (%s)\n",
                   staging_.c_str(), ec.message().c_str());
  } else {
    fs::rename(staging_, dir_, ec);
    if (ec)
      return Status::Error(dir_ + ": cannot move the finished output into place (" + ec.message() +
                           ")");
  }
  active_ = false;
  Release();
  return Status::Ok();
}

void StagedOutputDir::Abort() {
  if (active_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
    active_ = false;
  }
  Release();
}

void StagedOutputDir::Release() {
  staging_.clear();
  if (lock_fd_ < 0) return;
  // Remove the lock file only if it is ours (created here, or a stale one holding our text), and
  // while still holding the lock, so that no other writer can be holding it.
  bool ours = created_lock_;
  if (!ours) {
    std::string text;
    ours = ReadFileToString(lock_path_, &text).ok() && text == kLockText;
  }
  if (ours) unlink(lock_path_.c_str());
  close(lock_fd_);
  lock_fd_ = -1;
  created_lock_ = false;
}

}  // namespace sdslam
