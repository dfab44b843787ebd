// The fuzz suite in ctest: every reader against a few hundred seeded hostile variants of a valid
// file (tests/fuzz/mutator.h). Never a crash (the test process would die), never a hang (each
// case is timed), never silent garbage (an accepted input gives well-formed output, a refused
// one a message). SDSLAM_FUZZ_CASES sets the cases per target (default 300); SDSLAM_FUZZ_SEED
// the first seed. Figures: docs/testing.md.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/fuzz/fuzz_targets.h"
#include "tests/fuzz/mutator.h"

namespace sdslam::fuzz {
namespace {

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

class Fuzz : public ::testing::TestWithParam<std::string> {};

TEST_P(Fuzz, NeverCrashesHangsOrAcceptsGarbage) {
  const Target* target = FindTarget(GetParam());
  ASSERT_NE(target, nullptr);
  // The valid file is accepted: a reader that refuses everything would pass the rest.
  for (const std::string& seed : target->seeds) {
    const Outcome o = RunTarget(*target, seed);
    ASSERT_TRUE(o.accepted) << GetParam() << ": the valid seed is refused: " << o.error;
    ASSERT_TRUE(o.garbage.empty()) << o.garbage;
  }
  const int cases = EnvInt("SDSLAM_FUZZ_CASES", 300);
  const uint64_t first = static_cast<uint64_t>(EnvInt("SDSLAM_FUZZ_SEED", 1));
  int accepted = 0, refused = 0;
  double worst_ms = 0;
  for (int i = 0; i < cases; ++i) {
    const uint64_t seed = first * 1000003ULL + static_cast<uint64_t>(i) * 7919ULL + target->index;
    Mutator m(seed);
    const std::string data = m.Mutate(target->seeds[i % target->seeds.size()]);
    const auto t0 = std::chrono::steady_clock::now();
    const Outcome o = RunTarget(*target, data);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    worst_ms = std::max(worst_ms, ms);
    ASSERT_TRUE(o.garbage.empty())
        << GetParam() << " case " << i << " (mutator seed " << seed << "): accepted, but "
        << o.garbage << "\ninput: " << ::testing::PrintToString(data.substr(0, 600));
    ASSERT_LT(ms, 2000) << GetParam() << " case " << i << " (mutator seed " << seed << "): took "
                        << ms << " ms";
    ++(o.accepted ? accepted : refused);
  }
  std::printf(
      "fuzz %s: %d cases, %d accepted (well formed), %d refused with a message; slowest "
      "%.1f ms\n",
      GetParam().c_str(), cases, accepted, refused, worst_ms);
}

INSTANTIATE_TEST_SUITE_P(Readers, Fuzz,
                         ::testing::Values("calib", "times", "sequence_yaml", "poses", "tracks",
                                           "ply", "ply_binary", "vertices", "image", "depth",
                                           "frames_csv", "points_csv", "trajectory", "run_yaml",
                                           "vocabulary", "config", "sweep_config"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace sdslam::fuzz
