// `sdslam nrsfm` on a rigid cloth (exact for isometric NRSfM) and on degenerate input.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/experiments/run_sdslam.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::JsonNumber;
using testing::ReadAll;
using testing::Result;
using testing::RunSdslam;
using testing::TempDir;

TEST(NrsfmCommand, RigidClothNormalsAndShape) {
  TempDir dir;
  const std::string seq = dir / "seq";
  Result r = RunSdslam("simulate --scene mandala --level 0 --frames 61 --quiet --out " + seq);
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,15,30,45,60 --out " + (dir / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string json = ReadAll(dir / "out/metrics.json");
  EXPECT_LT(JsonNumber(json, "median_normal_error_deg"), 2.0) << json;
  EXPECT_LT(JsonNumber(json, "depth_rmse_percent"), 1.0) << json;
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "out/template.ply"));
  // Tracked by the gain-bias LK from frame 0 instead (measured: 0.9 px from the truth by frame
  // 20, 1.3 deg; by frame 60 the tracks have drifted 7 px and no shape survives that).
  r = RunSdslam("nrsfm --sequence " + seq +
                " --keyframes 0,5,10,15,20 --correspondences lk --out " + (dir / "lk"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string lk = ReadAll(dir / "lk/metrics.json");
  EXPECT_LT(JsonNumber(lk, "median_normal_error_deg"), 3.0) << lk;
  EXPECT_LT(JsonNumber(lk, "correspondence_rms_px"), 2.0) << lk;
  EXPECT_GT(JsonNumber(lk, "correspondence_rms_px"), 0.05) << lk;  // really tracked
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,20,10 --correspondences lk --out " +
                (dir / "order"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("must increase"), std::string::npos) << r.output;
}

// Issue 6's bars on the strongest level they name: mandala level 3, 5 keyframes, exact and
// 0.5 px correspondences (measured: 1.53 deg / 0.87 % and 1.43 deg / 0.79 %). Infinitesimal
// planarity alone solves almost no point here (7 of 310, the waves' curvature radius is
// comparable to the depth); the isometric refinement is what meets them.
TEST(NrsfmCommand, WavingClothLevelThreeMeetsTheBars) {
  TempDir dir;
  const std::string seq = dir / "seq";
  Result r = RunSdslam("simulate --scene mandala --level 3 --frames 61 --quiet --out " + seq);
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,15,30,45,60 --out " + (dir / "exact"));
  ASSERT_EQ(r.code, 0) << r.output;
  std::string json = ReadAll(dir / "exact/metrics.json");
  EXPECT_LT(JsonNumber(json, "median_normal_error_deg"), 5.0) << json;
  EXPECT_LT(JsonNumber(json, "depth_rmse_percent"), 2.0) << json;
  EXPECT_GT(JsonNumber(json, "solved"), 250) << json;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,15,30,45,60 --noise-px 0.5 --out " +
                (dir / "noisy"));
  ASSERT_EQ(r.code, 0) << r.output;
  json = ReadAll(dir / "noisy/metrics.json");
  EXPECT_LT(JsonNumber(json, "median_normal_error_deg"), 8.0) << json;
  EXPECT_LT(JsonNumber(json, "depth_rmse_percent"), 4.0) << json;
  // Without the refinement the same input is not solved: the test would catch it switched off.
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,15,30,45,60 --refine none --out " +
                (dir / "ip"));
  EXPECT_EQ(r.code, 1) << r.output;
}

TEST(NrsfmCommand, DegenerateInputFailsInTheSummary) {
  TempDir dir;
  const std::string seq = dir / "seq";
  Result r = RunSdslam(
      "simulate --scene mandala --level 1 --frames 12 --width 320 --height 240 --quiet --out " +
      seq);
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 5,5,5 --out " + (dir / "same"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("identical"), std::string::npos) << r.output;
  EXPECT_NE(ReadAll(dir / "same/metrics.json").find("\"ok\": false"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "same/template.ply"));
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,5 --out " + (dir / "two"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("at least 3 keyframes"), std::string::npos) << r.output;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,5,10 --refine bogus --out " +
                (dir / "b"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--refine must be isometric or none"), std::string::npos) << r.output;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,5,10 --correspondences sift --out " +
                (dir / "c"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("correspondences must be gt or lk"), std::string::npos) << r.output;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,5,10 --iso-neighbours 1 --out " +
                (dir / "k"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("iso.neighbours must be in 2..64 (--iso-neighbours)"), std::string::npos)
      << r.output;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,5,10 --noise-px inf --out " +
                (dir / "inf"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("expected a finite number, not 'inf'"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "inf"));
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,5,99 --out " + (dir / "far"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("keyframe 99 does not exist"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sdslam
