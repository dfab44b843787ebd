// libFuzzer entry point (built with -DSDSLAM_FUZZ=ON by clang): one binary per target, named
// fuzz_<target>; the target is chosen at compile time (SDSLAM_FUZZ_TARGET). Run e.g.
//   build-fuzz/bin/fuzz_ply -max_total_time=600 corpus/
// A crash, a sanitizer report or an uncaught exception stops it with the input saved; silent
// garbage (accepted but malformed) aborts too, so libFuzzer keeps that input as well.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const sdslam::fuzz::Target* target = sdslam::fuzz::FindTarget(SDSLAM_FUZZ_TARGET);
  if (!target) std::abort();
  const sdslam::fuzz::Outcome o =
      sdslam::fuzz::RunTarget(*target, std::string(reinterpret_cast<const char*>(data), size));
  if (!o.garbage.empty()) {
    std::fprintf(stderr, "silent garbage: %s\n", o.garbage.c_str());
    std::abort();
  }
  return 0;
}
