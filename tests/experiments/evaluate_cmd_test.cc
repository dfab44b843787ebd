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

// A run scored against a sequence it was not made on: run.yaml's image size and sequence
// fingerprint say so, and evaluate and report refuse (a plausible number otherwise: the same
// scene with another seed gives a few millimetres).
TEST(EvaluateCommand, RefusesARunOfAnotherSequence) {
  TempDir dir;
  const std::string a = dir / "a", b = dir / "b", c = dir / "c", copy = dir / "copy",
                    run = dir / "run";
  const std::string sim = "simulate --scene mandala --level 1 --frames 4 --quiet ";
  ASSERT_EQ(RunSdslam(sim + "--width 160 --height 120 --out " + a).code, 0);
  ASSERT_EQ(RunSdslam(sim + "--width 160 --height 120 --seed 2 --out " + b).code, 0);
  ASSERT_EQ(RunSdslam(sim + "--width 200 --height 150 --out " + c).code, 0);
  std::filesystem::copy(a, copy, std::filesystem::copy_options::recursive);
  Result r = RunSdslam("run --sequential --quiet --sequence " + a + " --out " + run);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string yaml = ReadAll(run + "/run.yaml");
  EXPECT_NE(yaml.find("image_size: [160, 120]"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("sequence_fingerprint: "), std::string::npos) << yaml;

  // Its own sequence, and a copy of it elsewhere: scored.
  EXPECT_EQ(RunSdslam("evaluate --quiet --run " + run + " --sequence " + a).code, 0);
  EXPECT_EQ(RunSdslam("evaluate --quiet --run " + run + " --sequence " + copy).code, 0);
  // Another seed of the same scene and size: the fingerprint.
  std::filesystem::remove(run + "/metrics.json");
  r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + b);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find(run + "/run.yaml: the run was made on another sequence"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(b + "'s "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--any-sequence"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(run + "/metrics.json"));  // nothing written
  // Another image size.
  r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + c);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("the run's images are 160x120 but " + c + "'s are 200x150"),
            std::string::npos)
      << r.output;
  // The copy's calibration edited (a comment only): no longer the same sequence.
  {
    const std::string calib = ReadAll(copy + "/calib.yaml") + "# edited\n";
    std::filesystem::remove(copy + "/calib.yaml");
    ASSERT_TRUE(WriteFileAtomic(copy + "/calib.yaml", calib).ok());
  }
  r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + copy);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("its fingerprint is"), std::string::npos) << r.output;
  // Told to: scored anyway.
  r = RunSdslam("evaluate --quiet --allow-empty --any-sequence --run " + run + " --sequence " + b);
  EXPECT_EQ(r.code, 0) << r.output;
  // The report checks the same.
  r = RunSdslam("report --quiet --no-thumbnails --run " + run + " --sequence " + b + " --out " +
                (dir / "page.html"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("the run was made on another sequence"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "page.html"));
  // Without --sequence the page takes its thumbnails from the folder run.yaml names: made
  // again with another seed there, it is another sequence, and the page has none, saying why.
  std::filesystem::remove_all(a);
  ASSERT_EQ(RunSdslam(sim + "--width 160 --height 120 --seed 3 --out " + a).code, 0);
  r = RunSdslam("report --quiet --run " + run + " --out " + (dir / "page2.html"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("is no longer the sequence the run was made on"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("no thumbnails"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sdslam
