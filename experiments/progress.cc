#include "experiments/progress.h"

#include <unistd.h>

#include <cstdio>

namespace sdslam {

ProgressLine::ProgressLine(std::string label, bool quiet)
    : label_(std::move(label)),
      quiet_(quiet),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void ProgressLine::Update(int done, int total) {
  if (quiet_ || total <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double secs = std::chrono::duration<double>(now - start_).count();
  const double rate = secs > 0 ? done / secs : 0;
  if (tty_) {
    if (done < total && std::chrono::duration<double>(now - last_print_).count() < 0.1) return;
    last_print_ = now;
    std::fprintf(stderr, "\r%s: %d/%d (%.1f/s)   ", label_.c_str(), done, total, rate);
    printed_ = true;
  } else {
    const int decile = done * 10 / total;
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %d/%d (%.1f/s)\n", label_.c_str(), done, total, rate);
  }
  std::fflush(stderr);
}

void ProgressLine::Note(const std::string& text) {
  if (quiet_) return;
  if (printed_ && tty_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s: %s\n", label_.c_str(), text.c_str());
  std::fflush(stderr);
}

void ProgressLine::Finish() {
  if (printed_ && tty_) std::fprintf(stderr, "\n");
  printed_ = false;
}

}  // namespace sdslam
