// Scoring a run against a sequence's ground truth, as docs/metrics.md defines it:
// per-frame scale fits and 3D errors under three protocols, scale drift, tracked fraction,
// and the trajectory error after a Sim(3) alignment.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/metrics/scale_fit.h"
#include "core/metrics/sim3.h"
#include "core/status.h"
#include "eval/track_drift.h"
#include "io/run_io.h"
#include "io/sequence.h"

namespace sdslam {

// The per-frame scale fits of docs/metrics.md; every one is always computed, the protocol says
// whose scales give scale_drift.
enum class ScaleProtocol { kRmse, kSdDefSlam, kNrSlam };
const char* ScaleProtocolName(ScaleProtocol p);  // rmse | sd-defslam | nr-slam
bool ParseScaleProtocol(const std::string& s, ScaleProtocol* p);

struct EvaluateOptions {
  ScaleProtocol protocol = ScaleProtocol::kRmse;  // which fit gives the scales for scale_drift
  int min_points = 20;  // frames with fewer usable points are not evaluated (SD-DefSLAM's code: 50)
  double depth_agreement =
      0.02;  // bilinear depth only when the 4 neighbours agree within this fraction
  double ate_max_time_diff =
      0.01;  // seconds: a trajectory pose matches the frame closest in time within this
  SdDefSlamScaleOptions sd_defslam;
  NrSlamScaleOptions nr_slam;
  bool Check(std::string* why) const;
};

struct FrameEvaluation {
  int frame = 0;
  int n_points = 0;  // points the run reports in this frame
  int n_usable = 0;  // with valid ground-truth depth, off tools
  bool evaluated = false;
  ScaleFit rmse, sd_defslam, nr_slam;
  // The camera against the surface it sees (gauge-free): the similarity that best maps the
  // frame's estimated points onto the true ones (Umeyama, camera frames) moves the estimated
  // camera (the origin) to its translation; `camera_offset_m` is that translation's length (in
  // the truth's metres), `camera_rot_deg` the similarity's rotation angle.
  bool camera_ok = false;
  double camera_offset_m = 0, camera_rot_deg = 0;
};

struct EvaluationResult {
  std::vector<FrameEvaluation> frames;  // one per frame with points, in frame order
  int frames_total = 0;                 // frames of the sequence
  int frames_with_points = 0;
  int frames_evaluated = 0;
  int frames_skipped_few_points = 0;  // had points, but fewer than min_points usable
  double rmse_mm = 0, mean_error_mm = 0, nr_slam_rmse_mm = 0;  // means over evaluated frames
  double scale_drift = 0, scale_max_over_min = 0;              // from the chosen protocol's scales
  double tracked_fraction = 0;
  int first_initialized_frame = -1;
  std::optional<double> ate_rmse_mm;  // absent with fewer than 3 matched poses
  int ate_frames = 0;
  double ate_scale = 0;
  std::optional<Sim3> ate_alignment;  // estimated camera centres -> true ones, when ate_rmse_mm
  std::optional<double> true_path_length_mm;  // of the true camera over the matched poses
  // RMS over evaluated frames of FrameEvaluation::camera_offset_m / camera_rot_deg: where the
  // estimate puts the camera relative to the surface it reconstructed. Unlike the ATE it does
  // not depend on where the estimate places the whole deforming scene in its world frame, which
  // monocular images do not determine (a rigid motion of camera and surface together changes
  // no pixel).
  std::optional<double> camera_surface_rmse_mm, camera_surface_rot_deg;
  // Sequences whose view is lost for a stretch (sequence.yaml camera_path.lost_frames
  // [begin, end)): how tracking came back (docs/metrics.md).
  // Points the run reported (every frame), and those on tool pixels of the ground-truth masks.
  long points_total = 0, points_on_tools = 0;
  std::optional<std::pair<int, int>> lost_frames;
  std::optional<int> recovered_after_frames;  // first OK / RELOCALIZED frame >= end, minus end
  std::string recovered_state;                // its state
  std::optional<double> tracked_fraction_after_return;
  std::optional<double> rmse_mm_before_loss, rmse_mm_after_return;  // as rmse_mm, per part
  // The points' tracks against their material points (eval/track_drift.h), when the sequence
  // has the true mesh.
  TrackDriftResult tracks;
};

// The true camera-frame point seen at pixel uv: the ground-truth depth there (bilinear when the
// four neighbours are valid and agree, else the nearest pixel), back-projected. False when the
// depth is 0, the pixel is on a tool, or uv is outside the image.
bool GroundTruthPointAt(const Camera& camera, const cv::Mat& depth, const cv::Mat& mask,
                        const Eigen::Vector2d& uv, double depth_agreement, Eigen::Vector3d* q);

// Fits all three protocols to one frame's points.
FrameEvaluation EvaluateFrame(const PointList& P, const PointList& Q, const EvaluateOptions& o);

// Reads the ground truth of the frames the run reports and scores it. Errors name what is wrong
// (a frame the sequence does not have, a sequence without ground truth).
// `progress` (optional) is called with (frames done, frames to do).
// The lost stretch [begin, end) a sequence.yaml records (camera_path.lost_frames), if any;
// errors name the file.
Status ReadLostFrames(const std::string& sequence_dir, std::optional<std::pair<int, int>>* lost);

Status EvaluateRun(const SequenceReader& sequence, const RunData& run, const EvaluateOptions& o,
                   EvaluationResult* r, const std::function<void(int, int)>& progress = nullptr);

// frames_eval.csv and metrics.json contents.
std::string FormatFramesEvalCsv(const EvaluationResult& r);
std::string FormatMetricsJson(const EvaluationResult& r, const EvaluateOptions& o,
                              const std::string& run_dir, const std::string& sequence_dir);

}  // namespace sdslam
