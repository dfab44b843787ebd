// The evaluator against numbers known in advance: runs built from a generated sequence's own
// ground truth, scaled, perturbed and thinned in known ways.
#include "eval/evaluate.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "core/metrics/sim3.h"
#include "core/random.h"
#include "io/atomic_file.h"
#include "io/run_io.h"
#include "sim/synthesize.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::TempDir;

constexpr int kFrames = 30;

class EvaluateTest : public ::testing::Test {
 protected:
  // A rigid cloth: its ground-truth depth interpolates to 1e-7 (a deforming mesh has creases
  // between triangles, where bilinear depth is off by up to ~0.05 mm; see DeformingSurface below).
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    SceneOptions o;
    o.scene = "mandala";
    o.level = 0;
    o.frames = kFrames;
    o.width = 320;
    o.height = 240;
    o.grid = 61;
    o.seed = 21;
    FolderSequenceWriter w(*dir_ / "seq");
    ASSERT_TRUE(SynthesizeSequence(o, &w, nullptr, nullptr).ok());
    ASSERT_TRUE(seq_.Open(*dir_ / "seq").ok());
    ASSERT_TRUE(seq_.LoadTracks(&tracks_).ok());
    ASSERT_TRUE(seq_.LoadPoses(&poses_).ok());
  }
  static void TearDownTestSuite() { delete dir_; }

  // True scale of frame t: the run's points are s_t times the truth.
  static double TrueScale(int t) { return 0.8 + 0.3 * std::sin(0.2 * t); }

  // A run whose points are s_t x (ground truth + noise), with outliers pushed back along the ray.
  RunData MakeRun(double noise_m, double outlier_fraction, int thin_every = 0, int thin_to = 0) {
    RunData run;
    run.dir = *dir_ / "run";
    Rng rng(77);
    std::map<int, int> count;
    for (const TrackRow& r : tracks_) {
      if (!r.visible) continue;
      if (thin_every > 0 && r.frame % thin_every == 0 && count[r.frame] >= thin_to) continue;
      ++count[r.frame];
      Eigen::Vector3d q = poses_[r.frame].world_from_cam.Inverse() * r.p_in_world;
      q += noise_m * Eigen::Vector3d(rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
      if (rng.Uniform() < outlier_fraction) q *= rng.Uniform(1.08, 1.2);
      run.points.push_back({r.frame, r.track_id, r.uv, TrueScale(r.frame) * q});
    }
    for (int t = 0; t < kFrames; ++t) {
      RunFrameRow f;
      f.frame = t;
      f.timestamp = seq_.times()[t];
      f.state = TrackingState::kOk;
      run.frames.push_back(f);
    }
    return run;
  }

  static TempDir* dir_;
  static SequenceReader seq_;
  static std::vector<TrackRow> tracks_;
  static std::vector<StampedPose> poses_;
};
TempDir* EvaluateTest::dir_ = nullptr;
SequenceReader EvaluateTest::seq_;
std::vector<TrackRow> EvaluateTest::tracks_;
std::vector<StampedPose> EvaluateTest::poses_;

TEST_F(EvaluateTest, ExactScaledPointsHaveNoErrorAndTheInverseScale) {
  RunData run = MakeRun(0, 0);
  // The trajectory: a scaled, rotated and shifted copy of the truth.
  const Rigid3d S(
      Eigen::Quaterniond(Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1, 0.2).normalized())),
      Eigen::Vector3d(2, -3, 0.5));
  for (const StampedPose& p : poses_) {
    Rigid3d T = S * p.world_from_cam;
    T.translation *= 0.25;
    run.trajectory.push_back({p.timestamp, T});
  }
  EvaluationResult r;
  ASSERT_TRUE(EvaluateRun(seq_, run, EvaluateOptions(), &r).ok());
  ASSERT_EQ(r.frames_evaluated, kFrames);
  std::vector<double> inv;
  for (const FrameEvaluation& e : r.frames) {
    ASSERT_TRUE(e.evaluated);
    EXPECT_GT(e.n_usable, 0.9 * e.n_points);
    for (const ScaleFit* f : {&e.rmse, &e.sd_defslam, &e.nr_slam}) {
      EXPECT_LT(f->error_m, 1e-6) << "frame " << e.frame;
      EXPECT_NEAR(f->scale * TrueScale(e.frame), 1.0, 1e-6) << "frame " << e.frame;
    }
    inv.push_back(1.0 / TrueScale(e.frame));
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  const double expected_drift =
      median({inv.end() - 10, inv.end()}) / median({inv.begin(), inv.begin() + 10});
  EXPECT_NEAR(r.scale_drift / expected_drift, 1.0, 1e-5);
  EXPECT_NEAR(r.scale_max_over_min / (*std::max_element(inv.begin(), inv.end()) /
                                      *std::min_element(inv.begin(), inv.end())),
              1.0, 1e-5);
  ASSERT_TRUE(r.ate_rmse_mm.has_value());
  EXPECT_LT(*r.ate_rmse_mm, 1e-3);
  EXPECT_EQ(r.ate_frames, kFrames);
  EXPECT_NEAR(r.ate_scale, 4.0, 1e-9);
  double path = 0;
  for (int t = 1; t < kFrames; ++t)
    path +=
        (poses_[t].world_from_cam.translation - poses_[t - 1].world_from_cam.translation).norm();
  ASSERT_TRUE(r.true_path_length_mm.has_value());
  EXPECT_NEAR(*r.true_path_length_mm, 1000 * path, 1e-9);
  ASSERT_TRUE(r.camera_surface_rmse_mm.has_value());
  EXPECT_LT(*r.camera_surface_rmse_mm, 1e-3);
  EXPECT_LT(*r.camera_surface_rot_deg, 1e-4);
  EXPECT_DOUBLE_EQ(r.tracked_fraction, 1.0);
}

// Each frame's points moved rigidly in the camera frame (a camera placed wrongly against the
// surface it sees): the camera-to-surface error is that motion's translation, in the truth's
// scale, whatever the per-frame scale of the run; the rotation its angle.
TEST_F(EvaluateTest, CameraSurfaceErrorIsTheRigidOffsetOfEachFrame) {
  RunData run = MakeRun(0, 0);
  auto motion = [](int t) {
    const Eigen::Matrix3d R(
        Eigen::AngleAxisd(0.01 * (t % 5), Eigen::Vector3d(1, 2, -0.5).normalized()));
    const Eigen::Vector3d shift(0.004 * std::cos(t), -0.003,
                                0.002 * (t % 3));  // metres, truth scale
    return std::make_pair(R, shift);
  };
  for (RunPointRow& p : run.points) {
    const auto [R, shift] = motion(p.frame);
    const double s = TrueScale(p.frame);
    // P = s (R Q + shift): Q = R^T (P / s - shift), the camera at -R^T shift.
    p.p_in_cam = s * (R * (p.p_in_cam / s) + shift);
  }
  EvaluationResult r;
  ASSERT_TRUE(EvaluateRun(seq_, run, EvaluateOptions(), &r).ok());
  ASSERT_EQ(r.frames_evaluated, kFrames);
  double sse = 0;
  for (const FrameEvaluation& e : r.frames) {
    const auto [R, shift] = motion(e.frame);
    ASSERT_TRUE(e.camera_ok);
    EXPECT_NEAR(e.camera_offset_m, shift.norm(), 1e-6) << "frame " << e.frame;
    EXPECT_NEAR(e.camera_rot_deg, 0.01 * (e.frame % 5) * 180 / M_PI, 1e-4) << "frame " << e.frame;
    sse += shift.squaredNorm();
  }
  ASSERT_TRUE(r.camera_surface_rmse_mm.has_value());
  EXPECT_NEAR(*r.camera_surface_rmse_mm, 1000 * std::sqrt(sse / kFrames), 1e-3);
}

// A short deforming sequence (mandala level 3, 8 frames, 320x240) written to `dir`, opened,
// with its true tracks and camera poses.
struct DeformingSequence {
  SequenceReader reader;
  std::vector<TrackRow> tracks;
  std::vector<StampedPose> poses;
};
void MakeDeformingSequence(const std::string& dir, DeformingSequence* out) {
  SceneOptions o;
  o.scene = "mandala";
  o.level = 3;
  o.frames = 8;
  o.width = 320;
  o.height = 240;
  o.seed = 4;
  FolderSequenceWriter w(dir);
  ASSERT_TRUE(SynthesizeSequence(o, &w, nullptr, nullptr).ok());
  ASSERT_TRUE(out->reader.Open(dir).ok());
  ASSERT_TRUE(out->reader.LoadTracks(&out->tracks).ok());
  ASSERT_TRUE(out->reader.LoadPoses(&out->poses).ok());
}

TEST_F(EvaluateTest, ExactPointsOnADeformingSurfaceAreLimitedOnlyByTheDepthMap) {
  TempDir d;
  DeformingSequence seq;
  ASSERT_NO_FATAL_FAILURE(MakeDeformingSequence(d / "seq", &seq));
  RunData run;
  for (const TrackRow& r : seq.tracks)
    if (r.visible)
      run.points.push_back({r.frame, r.track_id, r.uv,
                            2.0 * (seq.poses[r.frame].world_from_cam.Inverse() * r.p_in_world)});
  EvaluationResult r;
  ASSERT_TRUE(EvaluateRun(seq.reader, run, EvaluateOptions(), &r).ok());
  EXPECT_EQ(r.frames_evaluated, 8);
  EXPECT_LT(r.rmse_mm, 0.02);
  for (const FrameEvaluation& e : r.frames) EXPECT_NEAR(e.rmse.scale, 0.5, 1e-4);
}

// The tracks against their material points (eval/track_drift.h): the true tracks of a deforming
// surface (barycentric points of its mesh) have no error; a third of the points moved 5 px from
// frame 4 on are exactly the observations off by more than 4 px, frame by frame; without the
// mesh the figures are absent.
TEST_F(EvaluateTest, TracksAreComparedWithWhereTheirSurfacePointMoves) {
  TempDir d;
  DeformingSequence seq;
  ASSERT_NO_FATAL_FAILURE(MakeDeformingSequence(d / "seq", &seq));
  std::map<long, int> first;
  for (const TrackRow& r : seq.tracks)
    if (r.visible && !first.count(r.track_id)) first[r.track_id] = r.frame;
  RunData exact, moved;
  long later = 0, off = 0;
  std::map<int, std::pair<int, int>> per_frame;  // frame -> (later observations, moved ones)
  for (const TrackRow& r : seq.tracks) {
    if (!r.visible) continue;
    const Eigen::Vector3d p = seq.poses[r.frame].world_from_cam.Inverse() * r.p_in_world;
    exact.points.push_back({r.frame, r.track_id, r.uv, p});
    const bool shift = r.track_id % 3 == 0 && first[r.track_id] == 0 && r.frame >= 4;
    moved.points.push_back({r.frame, r.track_id, r.uv + Eigen::Vector2d(shift ? 5.0 : 0.0, 0), p});
    if (r.frame > first[r.track_id]) {
      ++later, off += shift;
      ++per_frame[r.frame].first, per_frame[r.frame].second += shift;
    }
  }
  ASSERT_GT(off, 100);
  EvaluationResult r;
  ASSERT_TRUE(EvaluateRun(seq.reader, exact, EvaluateOptions(), &r).ok());
  ASSERT_TRUE(r.tracks.available);
  EXPECT_EQ(r.tracks.points, static_cast<long>(first.size()));
  EXPECT_EQ(r.tracks.points_skipped, 0);
  EXPECT_EQ(r.tracks.observations, later);
  ASSERT_TRUE(r.tracks.p90_px.has_value());
  EXPECT_LT(*r.tracks.p90_px, 1e-3);
  EXPECT_EQ(*r.tracks.off_4px_fraction, 0.0);

  EvaluationResult m;
  ASSERT_TRUE(EvaluateRun(seq.reader, moved, EvaluateOptions(), &m).ok());
  EXPECT_NEAR(*m.tracks.off_4px_fraction, static_cast<double>(off) / later, 1e-12);
  EXPECT_LT(*m.tracks.median_px, 1e-3);
  for (const auto& [frame, counts] : per_frame) {
    ASSERT_TRUE(m.tracks.frames.count(frame)) << "frame " << frame;
    const TrackDriftFrame& f = m.tracks.frames.at(frame);
    EXPECT_EQ(f.observations, counts.first) << "frame " << frame;
    EXPECT_NEAR(f.off_4px_fraction, static_cast<double>(counts.second) / counts.first, 1e-12)
        << "frame " << frame;
  }
  const nlohmann::json j = nlohmann::json::parse(FormatMetricsJson(m, EvaluateOptions(), "r", "s"));
  EXPECT_NEAR(j["track_off_4px_fraction"].get<double>(), static_cast<double>(off) / later, 1e-9);
  EXPECT_EQ(j["track_observations"].get<double>(), static_cast<double>(later));
  const std::string csv = FormatFramesEvalCsv(m);
  EXPECT_NE(csv.find(",track_observations,track_error_px_median,track_off_4px_fraction\n"),
            std::string::npos);

  // Without the mesh: no figures, null in metrics.json, empty columns.
  std::filesystem::remove_all(d / "seq/groundtruth/mesh");
  EvaluationResult n;
  ASSERT_TRUE(EvaluateRun(seq.reader, moved, EvaluateOptions(), &n).ok());
  EXPECT_FALSE(n.tracks.available);
  const nlohmann::json k = nlohmann::json::parse(FormatMetricsJson(n, EvaluateOptions(), "r", "s"));
  for (const char* key :
       {"track_points", "track_observations", "track_error_px_median", "track_off_4px_fraction"})
    EXPECT_TRUE(k[key].is_null()) << key;
  EXPECT_NE(FormatFramesEvalCsv(n).find(",,,\n"), std::string::npos);
}

// A mesh that does not match its vertices.bin is an error naming the file.
TEST_F(EvaluateTest, TrackFiguresFromABrokenMeshFailClearly) {
  TempDir d;
  std::filesystem::copy(*dir_ / "seq", d / "seq", std::filesystem::copy_options::recursive);
  ASSERT_TRUE(WriteFileAtomic(d / "seq/groundtruth/mesh/vertices.bin", "12345").ok());
  SequenceReader s;
  ASSERT_TRUE(s.Open(d / "seq").ok());
  EvaluationResult r;
  const Status st = EvaluateRun(s, MakeRun(0, 0), EvaluateOptions(), &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("vertices.bin"), std::string::npos) << st.message();
}

TEST_F(EvaluateTest, GaussianNoiseGivesSigmaTimesRootThree) {
  const double sigma = 0.002;
  EvaluationResult r;
  ASSERT_TRUE(EvaluateRun(seq_, MakeRun(sigma, 0), EvaluateOptions(), &r).ok());
  EXPECT_NEAR(r.rmse_mm, 1000 * sigma * std::sqrt(3.0), 0.1 * 1000 * sigma * std::sqrt(3.0));
  // The mean of a 3D Gaussian's norm is sigma * 2 sqrt(2/pi).
  EXPECT_NEAR(r.mean_error_mm, 1000 * sigma * 2 * std::sqrt(2 / M_PI), 0.1 * 1000 * sigma * 1.6);
}

TEST_F(EvaluateTest, RobustProtocolsResistGrossOutliers) {
  EvaluationResult clean, dirty;
  ASSERT_TRUE(EvaluateRun(seq_, MakeRun(0.001, 0), EvaluateOptions(), &clean).ok());
  ASSERT_TRUE(EvaluateRun(seq_, MakeRun(0.001, 0.15), EvaluateOptions(), &dirty).ok());
  // rmse is pulled by the outliers: squared errors and a biased scale.
  EXPECT_GT(dirty.rmse_mm, 5 * clean.rmse_mm);
  // nr-slam drops them: its error stays near the clean value.
  EXPECT_LT(dirty.nr_slam_rmse_mm, 1.3 * clean.nr_slam_rmse_mm);
  // sd-defslam's scale stays at the truth (its error is a mean over all points by definition,
  // so it grows by about outlier fraction x outlier size: 15 % x ~10 cm, not more).
  double worst_sd = 0, worst_rmse = 0;
  for (const FrameEvaluation& e : dirty.frames) {
    worst_sd = std::max(worst_sd, std::abs(e.sd_defslam.scale * TrueScale(e.frame) - 1));
    worst_rmse = std::max(worst_rmse, std::abs(e.rmse.scale * TrueScale(e.frame) - 1));
  }
  EXPECT_LT(worst_sd, 0.005);
  EXPECT_GT(worst_rmse, 0.015);
  EXPECT_LT(dirty.mean_error_mm - clean.mean_error_mm, 0.15 * 150);
  EXPECT_LT(dirty.mean_error_mm, dirty.rmse_mm);
}

TEST_F(EvaluateTest, FramesWithTooFewPointsAreSkippedAndCounted) {
  EvaluationResult r;
  // Every 4th frame keeps only 10 points (frames 0, 4, ..., 28: 8 frames).
  ASSERT_TRUE(EvaluateRun(seq_, MakeRun(0, 0, 4, 10), EvaluateOptions(), &r).ok());
  EXPECT_EQ(r.frames_skipped_few_points, 8);
  EXPECT_EQ(r.frames_evaluated, kFrames - 8);
  EXPECT_EQ(r.frames_with_points, kFrames);
  for (const FrameEvaluation& e : r.frames) EXPECT_EQ(e.evaluated, e.frame % 4 != 0);
}

// Every frame with 10 points: nothing is evaluated, and metrics.json says so with nulls, not a
// perfect 0.
TEST_F(EvaluateTest, NothingEvaluatedIsNullNotZero) {
  EvaluationResult r;
  ASSERT_TRUE(EvaluateRun(seq_, MakeRun(0, 0, 1, 10), EvaluateOptions(), &r).ok());
  EXPECT_EQ(r.frames_evaluated, 0);
  const nlohmann::json j = nlohmann::json::parse(FormatMetricsJson(r, EvaluateOptions(), "r", "s"));
  for (const char* k :
       {"rmse_mm", "mean_error_mm", "nr_slam_rmse_mm", "scale_drift", "scale_max_over_min"})
    EXPECT_TRUE(j[k].is_null()) << k << " = " << j[k];
  EXPECT_EQ(j["frames_evaluated"], 0);
  // With frames evaluated, they are numbers.
  ASSERT_TRUE(EvaluateRun(seq_, MakeRun(0, 0), EvaluateOptions(), &r).ok());
  const nlohmann::json k = nlohmann::json::parse(FormatMetricsJson(r, EvaluateOptions(), "r", "s"));
  EXPECT_TRUE(k["rmse_mm"].is_number());
  EXPECT_TRUE(k["scale_drift"].is_number());
}

TEST_F(EvaluateTest, TrackedFractionCountsFromInitialisation) {
  RunData run = MakeRun(0, 0);
  for (int t = 0; t < 5; ++t) run.frames[t].state = TrackingState::kNotInitialized;
  run.frames[10].state = TrackingState::kLost;
  run.frames[11].state = TrackingState::kRelocalized;
  EvaluationResult r;
  ASSERT_TRUE(EvaluateRun(seq_, run, EvaluateOptions(), &r).ok());
  EXPECT_EQ(r.first_initialized_frame, 5);
  EXPECT_DOUBLE_EQ(r.tracked_fraction, 24.0 / 25.0);
}

// A sequence with no lost stretch has none of those metrics (null), and no point on a tool.
TEST_F(EvaluateTest, NoLostStretchNoToolGiveNullAndZero) {
  EvaluationResult r;
  const RunData run = MakeRun(0, 0);
  ASSERT_TRUE(EvaluateRun(seq_, run, EvaluateOptions(), &r).ok());
  const nlohmann::json j = nlohmann::json::parse(FormatMetricsJson(r, EvaluateOptions(), "r", "s"));
  for (const char* k : {"lost_frame_begin", "recovered_after_frames",
                        "tracked_fraction_after_return", "rmse_mm_before_loss"})
    EXPECT_TRUE(j[k].is_null()) << k;
  EXPECT_EQ(j["points_total"], static_cast<long>(run.points.size()));
  EXPECT_EQ(j["tool_point_fraction"], 0.0);
}

// The exploration scene's lost stretch: how the run came back after it, from its states and
// its points; and points on tools counted from the exact masks.
TEST(EvaluateLoss, RecoveryAfterTheLostStretchAndPointsOnTools) {
  TempDir dir;
  SceneOptions o;
  o.scene = "exploration";
  o.frames = 60;
  o.width = 160;
  o.height = 120;
  o.tools = 1;
  o.tool_style.size = 3;
  o.tool_style.span = 0.9;
  FolderSequenceWriter w(dir / "seq");
  ASSERT_TRUE(SynthesizeSequence(o, &w, nullptr, nullptr).ok());
  SequenceReader seq;
  ASSERT_TRUE(seq.Open(dir / "seq").ok());
  std::vector<TrackRow> tracks;
  std::vector<StampedPose> poses;
  ASSERT_TRUE(seq.LoadTracks(&tracks).ok());
  ASSERT_TRUE(seq.LoadPoses(&poses).ok());
  const std::string yaml = testing::ReadAll(dir / "seq/sequence.yaml");
  int begin = 0, end = 0;
  const size_t at = yaml.find("lost_frames: [");
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(std::sscanf(yaml.c_str() + at, "lost_frames: [%d, %d]", &begin, &end), 2);
  ASSERT_LT(end + 3, o.frames);
  // LOST over the stretch and 2 frames after it, RELOCALIZED at end + 2, OK after; exact
  // points before, points with millimetres of error after; a point at every 8th
  // pixel of every frame too, which counts against the tool masks.
  RunData run;
  run.dir = dir / "run";
  for (int t = 0; t < o.frames; ++t) {
    RunFrameRow f;
    f.frame = t;
    f.timestamp = seq.times()[t];
    f.state = t >= begin && t < end + 2 ? TrackingState::kLost
              : t == end + 2            ? TrackingState::kRelocalized
                                        : TrackingState::kOk;
    run.frames.push_back(f);
  }
  long on_tools = 0, total = 0;
  for (const TrackRow& r : tracks) {
    if (!r.visible || (r.frame >= begin && r.frame < end + 2)) continue;
    Eigen::Vector3d q = poses[r.frame].world_from_cam.Inverse() * r.p_in_world;
    const double k = static_cast<double>(r.track_id);
    if (r.frame >= end)  // about 3 mm of error per coordinate after the return
      q += 0.003 * Eigen::Vector3d(std::sin(k), std::cos(1.3 * k), std::sin(0.7 * k + 1));
    run.points.push_back({r.frame, r.track_id, r.uv, q});
  }
  for (int t = 0; t < o.frames; ++t) {
    cv::Mat mask;
    ASSERT_TRUE(seq.LoadMask(t, &mask).ok());
    for (int y = 4; y < o.height; y += 8)
      for (int x = 4; x < o.width; x += 8) {
        run.points.push_back(
            {t, 100000 + y * o.width + x, Eigen::Vector2d(x, y), Eigen::Vector3d(NAN, NAN, NAN)});
        on_tools += mask.at<uint8_t>(y, x) != 0;
      }
  }
  for (const RunPointRow& p : run.points) {
    ++total;
    if (p.point_id < 100000) {
      cv::Mat mask;
      ASSERT_TRUE(seq.LoadMask(p.frame, &mask).ok());
      const int x = static_cast<int>(std::lround(p.uv.x())),
                y = static_cast<int>(std::lround(p.uv.y()));
      if (x >= 0 && y >= 0 && x < o.width && y < o.height) on_tools += mask.at<uint8_t>(y, x) != 0;
    }
  }
  EvaluationResult r;
  ASSERT_TRUE(EvaluateRun(seq, run, EvaluateOptions(), &r).ok());
  ASSERT_TRUE(r.lost_frames.has_value());
  EXPECT_EQ(r.lost_frames->first, begin);
  EXPECT_EQ(r.lost_frames->second, end);
  ASSERT_TRUE(r.recovered_after_frames.has_value());
  EXPECT_EQ(*r.recovered_after_frames, 2);
  EXPECT_EQ(r.recovered_state, "RELOCALIZED");
  EXPECT_DOUBLE_EQ(*r.tracked_fraction_after_return,
                   static_cast<double>(o.frames - end - 2) / (o.frames - end));
  ASSERT_TRUE(r.rmse_mm_before_loss && r.rmse_mm_after_return);
  EXPECT_LT(*r.rmse_mm_before_loss, 0.05);
  EXPECT_GT(*r.rmse_mm_after_return, 1.0) << "the depth error after the return";
  EXPECT_EQ(r.points_total, total);
  EXPECT_EQ(r.points_on_tools, on_tools);
  EXPECT_GT(on_tools, 0) << "a large tool is in view";
}

TEST_F(EvaluateTest, ErrorsNameTheProblem) {
  EvaluationResult r;
  RunData run = MakeRun(0, 0);
  run.points.push_back({kFrames + 5, 1, {10, 10}, {0, 0, 1}});
  Status st = EvaluateRun(seq_, run, EvaluateOptions(), &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("frame 35 does not exist"), std::string::npos) << st.message();

  // A points.csv with a missing column.
  TempDir d;
  ASSERT_TRUE(WriteFileAtomic(d / "frames.csv", kFramesHeader).ok());
  ASSERT_TRUE(WriteFileAtomic(d / "points.csv", "frame,point_id,u,v,x,y\n0,1,2,3,4,5\n").ok());
  st = ReadRun(d.path(), &run);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("points.csv: missing column 'z'"), std::string::npos) << st.message();

  // A sequence without ground truth.
  TempDir bare;
  namespace fs = std::filesystem;
  fs::copy(*dir_ / "seq", bare / "seq", fs::copy_options::recursive);
  fs::remove_all(bare / "seq/groundtruth");
  SequenceReader s;
  ASSERT_TRUE(s.Open(bare / "seq").ok());
  st = EvaluateRun(s, MakeRun(0, 0), EvaluateOptions(), &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("no ground truth"), std::string::npos) << st.message();

  EvaluateOptions bad;
  bad.min_points = 1;
  st = EvaluateRun(seq_, MakeRun(0, 0), bad, &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("min points 1 must be >= 3"), std::string::npos) << st.message();
  ScaleProtocol p;
  EXPECT_FALSE(ParseScaleProtocol("orb-slam", &p));
  ASSERT_TRUE(ParseScaleProtocol("nr-slam", &p));
  EXPECT_EQ(p, ScaleProtocol::kNrSlam);
}

}  // namespace
}  // namespace sdslam
