// Runs the sdslam binary as a user would, capturing its exit code and output.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace sdslam::testing {

struct Result {
  int code;
  std::string output;
};

inline Result RunSdslam(const std::string& args) {
  const std::string cmd = std::string(SDSLAM_BIN) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace sdslam::testing
