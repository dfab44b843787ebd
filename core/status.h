// Status: the result of an operation that can fail on bad input or bad options.
// Programmer mistakes use SDSLAM_CHECK (aborts); expected failures of an algorithm
// belong in its summary struct, not here.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

namespace sdslam {

class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message)); }
  bool ok() const { return !failed_; }
  const std::string& message() const { return message_; }
  // Prepends context, e.g. the file name: "calib.yaml: missing key Camera.fx".
  Status WithContext(const std::string& context) const;

 private:
  explicit Status(std::string message) : failed_(true), message_(std::move(message)) {}
  bool failed_ = false;
  std::string message_;
};

[[noreturn]] void CheckFailed(const char* file, int line, const char* condition,
                              const std::string& message);

}  // namespace sdslam

#define SDSLAM_CHECK(cond)                                             \
  do {                                                                 \
    if (!(cond)) ::sdslam::CheckFailed(__FILE__, __LINE__, #cond, ""); \
  } while (0)
#define SDSLAM_CHECK_MSG(cond, msg)                                       \
  do {                                                                    \
    if (!(cond)) ::sdslam::CheckFailed(__FILE__, __LINE__, #cond, (msg)); \
  } while (0)
// Returns the status from the enclosing function when it is an error.
#define SDSLAM_RETURN_IF_ERROR(expr) \
  do {                               \
    ::sdslam::Status _st = (expr);   \
    if (!_st.ok()) return _st;       \
  } while (0)
