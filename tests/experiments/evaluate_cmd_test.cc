// `sdslam evaluate` run as a user would: files written, table printed, errors named.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.h"
#include "io/run_io.h"
#include "io/sequence.h"
#include "tests/experiments/run_sdslam.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::ReadAll;
using testing::Result;
using testing::RunSdslam;
using testing::TempDir;

TEST(EvaluateCommand, ScoresARunBuiltFromTheGroundTruth) {
  TempDir dir;
  const std::string seq = dir / "seq", run = dir / "run";
  Result r = RunSdslam(
      "simulate --scene mandala --level 1 --frames 6 --width 160 --height 120 --grid 41 --quiet "
      "--out " +
      seq);
  ASSERT_EQ(r.code, 0) << r.output;
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(seq).ok());
  std::vector<TrackRow> tracks;
  std::vector<StampedPose> poses;
  ASSERT_TRUE(reader.LoadTracks(&tracks).ok());
  ASSERT_TRUE(reader.LoadPoses(&poses).ok());
  std::string frames = kFramesHeader, points = kPointsHeader, traj;
  for (int t = 0; t < 6; ++t) {
    RunFrameRow f;
    f.frame = t;
    f.timestamp = reader.times()[t];
    f.state = TrackingState::kOk;
    AppendFrameRow(&frames, f);
    traj += FormatTumLine(poses[t].timestamp, poses[t].world_from_cam);
  }
  for (const TrackRow& t : tracks)
    if (t.visible)
      AppendPointRow(&points, {t.frame, t.track_id, t.uv,
                               3.0 * (poses[t.frame].world_from_cam.Inverse() * t.p_in_world)});
  ASSERT_TRUE(MakeDirectories(run).ok());
  ASSERT_TRUE(WriteFileAtomic(run + "/frames.csv", frames).ok());
  ASSERT_TRUE(WriteFileAtomic(run + "/points.csv", points).ok());
  ASSERT_TRUE(WriteFileAtomic(run + "/trajectory.txt", traj).ok());

  r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + seq + " --protocol sd-defslam");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("rmse_mm"), std::string::npos);
  EXPECT_NE(r.output.find("6 / 6"), std::string::npos) << r.output;
  const std::string json = ReadAll(run + "/metrics.json");
  for (const char* key :
       {"\"rmse_mm\"", "\"mean_error_mm\"", "\"scale_drift\"", "\"scale_max_over_min\"",
        "\"frames_evaluated\": 6", "\"frames_total\": 6", "\"tracked_fraction\": 1",
        "\"ate_rmse_mm\"", "\"protocol\": \"sd-defslam\"", "\"min_points\": 20",
        "\"inlier_sigmas\": 2.5"})
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  const std::string csv = ReadAll(run + "/frames_eval.csv");
  EXPECT_EQ(csv.rfind("frame,n_points,n_usable,evaluated,scale_rmse,error_rmse_m", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);

  // Errors.
  r = RunSdslam("evaluate --run " + (dir / "nothing") + " --sequence " + seq);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no such run folder"), std::string::npos) << r.output;
  r = RunSdslam("evaluate --run " + run);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--sequence"), std::string::npos) << r.output;
  r = RunSdslam("evaluate --run " + run + " --sequence " + seq + " --protocol best");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("'best' is not one of rmse|sd-defslam|nr-slam"), std::string::npos)
      << r.output;

  // Nothing evaluable is not a perfect score (issue 18, defect 6): null scores and exit 1,
  // unless --allow-empty.
  r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + seq + " --min-points 100000");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("the scores are null, not zero"), std::string::npos) << r.output;
  EXPECT_NE(ReadAll(run + "/metrics.json").find("\"rmse_mm\": null"), std::string::npos);
  EXPECT_NE(ReadAll(run + "/metrics.json").find("\"scale_drift\": null"), std::string::npos);
  r = RunSdslam("evaluate --quiet --allow-empty --run " + run + " --sequence " + seq +
                " --min-points 100000");
  EXPECT_EQ(r.code, 0) << r.output;

  // Infinite depth in the ground truth is no surface, not an infinite error (defect 8).
  cv::Mat depth = cv::imread(seq + "/groundtruth/depth/000002.tiff", cv::IMREAD_UNCHANGED);
  depth.setTo(std::numeric_limits<float>::infinity());
  ASSERT_TRUE(cv::imwrite(seq + "/groundtruth/depth/000002.tiff", depth));
  r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + seq);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("5 / 6"), std::string::npos) << r.output;
  const double rmse = testing::JsonNumber(ReadAll(run + "/metrics.json"), "rmse_mm");
  EXPECT_TRUE(std::isfinite(rmse) && rmse >= 0 && rmse < 5) << rmse;
}

}  // namespace
}  // namespace sdslam
