// sdslam vocabulary as a user runs it: trains on a short sequence, writes a vocabulary that
// loads and describes the frames it learnt from, and refuses bad input with the file named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "slam/features/orb_matcher.h"
#include "slam/features/vocabulary.h"
#include "tests/experiments/run_sdslam.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::ReadAll;
using testing::RunSdslam;

TEST(VocabularyCommand, TrainsAVocabularyThatLoadsAndRefusesBadInput) {
  testing::TempDir dir;
  const std::string seq = dir.path() + "/seq", out = dir.path() + "/voc";
  ASSERT_EQ(RunSdslam("simulate --scene mandala --frames 12 --width 320 --height 240 --quiet "
                      "--out " +
                      seq)
                .code,
            0);
  testing::Result r = RunSdslam("vocabulary --quiet --sequences " + seq +
                                " --every 2 --branching 6 --depth 3 --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  Vocabulary v;
  const Status st = Vocabulary::Load(out + "/vocabulary.bin", &v);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(v.branching(), 6);
  EXPECT_EQ(v.depth(), 3);
  EXPECT_GT(v.num_words(), 100);
  EXPECT_LE(v.num_words(), 216);
  const std::string yaml = ReadAll(out + "/vocabulary.yaml");
  EXPECT_NE(yaml.find("frames: 6"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("words: " + std::to_string(v.num_words())), std::string::npos);
  // Run again over it: sdslam wrote it, so it is replaced.
  r = RunSdslam("vocabulary --quiet --sequences " + seq + " --every 4 --depth 2 --out " + out);
  EXPECT_EQ(r.code, 0) << r.output;
  // A missing sequence, a folder sdslam did not write, a bad option: errors, nothing written.
  r = RunSdslam("vocabulary --quiet --sequences " + dir.path() + "/nope --out " + dir.path() +
                "/v2");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("nope"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/v2"));
  std::filesystem::create_directories(dir.path() + "/mine");
  std::ofstream(dir.path() + "/mine/notes.txt") << "my notes";
  r = RunSdslam("vocabulary --quiet --sequences " + seq + " --out " + dir.path() + "/mine");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_EQ(ReadAll(dir.path() + "/mine/notes.txt"), "my notes");
  r = RunSdslam("vocabulary --quiet --sequences " + seq + " --branching 1 --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("branching"), std::string::npos) << r.output;
  // A run with a vocabulary file that is not one: the file is named.
  std::ofstream(dir.path() + "/bad.bin") << "not a vocabulary";
  r = RunSdslam("run --quiet --sequential --sequence " + seq + " --vocabulary " + dir.path() +
                "/bad.bin --out " + dir.path() + "/run");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("bad.bin"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/run"));
  // ... and the trained one works.
  r = RunSdslam("run --quiet --sequential --sequence " + seq + " --vocabulary " + out + " --out " +
                dir.path() + "/run");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(ReadAll(dir.path() + "/run/run.yaml").find(out + "/vocabulary.bin"), std::string::npos);
}

}  // namespace
}  // namespace sdslam
