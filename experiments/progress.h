// Progress on the terminal: a rewriting line on a TTY, a line every 10 % otherwise.
#pragma once

#include <chrono>
#include <string>

namespace sdslam {

class ProgressLine {
 public:
  explicit ProgressLine(std::string label, bool quiet = false);
  void Update(int done, int total);
  void Finish();
  // A message on its own line (clearing the progress line on a terminal).
  void Note(const std::string& text);

 private:
  std::string label_;
  bool quiet_, tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_print_;
  bool printed_ = false;
};

}  // namespace sdslam
