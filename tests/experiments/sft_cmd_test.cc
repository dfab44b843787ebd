// `sdslam sft` then `sdslam evaluate`, as a user runs them: a complete run folder, scored.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/experiments/run_sdslam.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::ReadAll;
using testing::Result;
using testing::RunSdslam;
using testing::TempDir;

TEST(SftCommand, WritesARunFolderThatEvaluateScores) {
  TempDir dir;
  const std::string seq = dir / "seq", run = dir / "run";
  Result r = RunSdslam(
      "simulate --scene mandala --level 1 --frames 8 --width 320 --height 240 --grid 41 --quiet "
      "--out " +
      seq);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* corr : {"gt", "lk"}) {
    r = RunSdslam("sft --quiet --sequence " + seq + " --out " + run +
                  " --noise-px 0.5 --correspondences " + corr);
    ASSERT_EQ(r.code, 0) << r.output;
    for (const char* f : {"run.yaml", "trajectory.txt", "frames.csv", "points.csv",
                          "map/template_rest.ply", "map/template_final.ply"})
      EXPECT_TRUE(std::filesystem::is_regular_file(run + "/" + f)) << f;
    EXPECT_NE(ReadAll(run + "/run.yaml").find("correspondences: " + std::string(corr)),
              std::string::npos);
    r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + seq);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(ReadAll(run + "/metrics.json").find("\"frames_evaluated\": 8"), std::string::npos)
        << ReadAll(run + "/metrics.json");
  }
}

// The plane template (the system's plane start) against the true one on a rigid, tilted cloth:
// the true template tracks to a fraction of a millimetre, the plane carries the error of the
// first view's tilt (a few millimetres at 320x240).
TEST(SftCommand, ThePlaneTemplateCarriesTheFirstViewsTilt) {
  TempDir dir;
  const std::string seq = dir / "seq";
  Result r = RunSdslam(
      "simulate --scene mandala --level 0 --frames 6 --width 320 --height 240 --grid 41 --quiet "
      "--out " +
      seq);
  ASSERT_EQ(r.code, 0) << r.output;
  double rmse[2];
  for (int k = 0; k < 2; ++k) {
    const std::string run = dir / (k ? "plane" : "truth");
    r = RunSdslam("sft --quiet --sequence " + seq + " --out " + run + " --template " +
                  (k ? "plane" : "truth"));
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(ReadAll(run + "/run.yaml").find(std::string("template: ") + (k ? "plane" : "truth")),
              std::string::npos);
    r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + seq);
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string m = ReadAll(run + "/metrics.json");
    const size_t at = m.find("\"rmse_mm\": ");
    ASSERT_NE(at, std::string::npos) << m;
    rmse[k] = std::atof(m.c_str() + at + 11);
  }
  std::printf("  rmse_mm: true template %.2f, plane %.2f\n", rmse[0], rmse[1]);
  // Measured: 0.02 and 5.70 mm. The option ignored (the true template again) fails the lower
  // bound, a plane template the tracking cannot follow the upper (the per-frame scale of the
  // evaluation absorbs the plane's depth, so that is not checked here).
  EXPECT_LT(rmse[0], 0.5);
  EXPECT_GT(rmse[1], 2.0);
  EXPECT_LT(rmse[1], 12.0);
}

TEST(SftCommand, BadOptionsFailClearly) {
  TempDir dir;
  Result r = RunSdslam("sft --sequence " + (dir / "none") + " --out " + (dir / "run"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no such sequence folder"), std::string::npos) << r.output;
  r = RunSdslam("sft --sequence " + (dir / "none") + " --out " + (dir / "run") + " --grid 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("grid 2 out of range"), std::string::npos) << r.output;
  r = RunSdslam("sft --sequence x --out y --bending wobbly");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("'wobbly' is not one of length|vector|none"), std::string::npos)
      << r.output;
  r = RunSdslam("sft --sequence x --out y --template flat");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("template must be truth or plane, not 'flat'"), std::string::npos)
      << r.output;
  r = RunSdslam("sft --sequence x --out y --predict-nodes 1.5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("predict_nodes must be in [0, 1]"), std::string::npos) << r.output;
  r = RunSdslam("sft --sequence x --out y --thresholds 5,a");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--thresholds"), std::string::npos) << r.output;
  // An infinite noise made every observation NaN and the run a silent nothing; a negative
  // frame count ran every frame.
  r = RunSdslam("sft --sequence x --out y --noise-px inf");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("expected a finite number, not 'inf'"), std::string::npos) << r.output;
  r = RunSdslam("sft --sequence x --out y --frames -5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("frames must be >= 0"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sdslam
