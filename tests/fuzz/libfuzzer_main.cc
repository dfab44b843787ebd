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

// With SDSLAM_FUZZ_SEED_DIR set, the target's valid seed files are written there first: pass
// the same folder as the corpus so that libFuzzer starts from a file the reader accepts.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("SDSLAM_FUZZ_SEED_DIR");
  const sdslam::fuzz::Target* target = sdslam::fuzz::FindTarget(SDSLAM_FUZZ_TARGET);
  if (!target) std::abort();
  if (dir && *dir)
    for (size_t i = 0; i < target->seeds.size(); ++i) {
      const std::string path = std::string(dir) + "/seed_" + std::to_string(i);
      if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
        std::fwrite(target->seeds[i].data(), 1, target->seeds[i].size(), f);
        std::fclose(f);
      }
    }
  return 0;
}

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
