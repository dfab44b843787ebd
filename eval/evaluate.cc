#include "eval/evaluate.h"

#include <filesystem>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/enum_names.h"
#include "core/metrics/sim3.h"
#include "io/json_writer.h"
#include "io/text_io.h"

namespace sdslam {

const char* ScaleProtocolName(ScaleProtocol p) {
  return p == ScaleProtocol::kSdDefSlam ? "sd-defslam"
         : p == ScaleProtocol::kNrSlam  ? "nr-slam"
                                        : "rmse";
}

bool ParseScaleProtocol(const std::string& s, ScaleProtocol* p) {
  return ParseByName(s, {ScaleProtocol::kRmse, ScaleProtocol::kSdDefSlam, ScaleProtocol::kNrSlam},
                     ScaleProtocolName, p);
}

bool EvaluateOptions::Check(std::string* why) const {
  std::ostringstream s;
  if (min_points < 3)
    s << "min points " << min_points << " must be >= 3";
  else if (!(depth_agreement >= 0) || depth_agreement > 1)
    s << "depth agreement " << depth_agreement << " out of range 0..1";
  else if (!(sd_defslam.inlier_sigmas > 0) || sd_defslam.max_hypotheses < 1)
    s << "sd-defslam options out of range";
  else if (!(nr_slam.keep_fraction > 0) || nr_slam.keep_fraction > 1 ||
           !(nr_slam.iqr_factor >= 0) || nr_slam.iterations < 1)
    s << "nr-slam options out of range";
  if (s.str().empty()) return true;
  if (why) *why = s.str();
  return false;
}

bool GroundTruthPointAt(const Camera& cam, const cv::Mat& depth, const cv::Mat& mask,
                        const Eigen::Vector2d& uv, double agreement, Eigen::Vector3d* q) {
  if (!std::isfinite(uv.x()) || !std::isfinite(uv.y())) return false;
  const int xn = static_cast<int>(std::lround(uv.x())), yn = static_cast<int>(std::lround(uv.y()));
  if (xn < 0 || yn < 0 || xn >= depth.cols || yn >= depth.rows) return false;
  if (!mask.empty() && mask.at<uchar>(yn, xn) != 0) return false;
  double z = depth.at<float>(yn, xn);
  const int x0 = static_cast<int>(std::floor(uv.x())), y0 = static_cast<int>(std::floor(uv.y()));
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < depth.cols && y0 + 1 < depth.rows) {
    const float d00 = depth.at<float>(y0, x0), d01 = depth.at<float>(y0, x0 + 1);
    const float d10 = depth.at<float>(y0 + 1, x0), d11 = depth.at<float>(y0 + 1, x0 + 1);
    const float lo = std::min({d00, d01, d10, d11}), hi = std::max({d00, d01, d10, d11});
    if (lo > 0 && hi - lo <= agreement * lo) {
      const double a = uv.x() - x0, b = uv.y() - y0;
      z = (1 - a) * (1 - b) * d00 + a * (1 - b) * d01 + (1 - a) * b * d10 + a * b * d11;
    }
  }
  if (!(z > 0) || !std::isfinite(z)) return false;  // no surface (0) or an invalid sample
  *q = cam.Unproject(uv, z);
  return true;
}

FrameEvaluation EvaluateFrame(const PointList& P, const PointList& Q, const EvaluateOptions& o) {
  FrameEvaluation e;
  e.n_usable = static_cast<int>(P.size());
  if (e.n_usable < o.min_points) return e;
  e.rmse = FitScaleRmse(P, Q);
  e.sd_defslam = FitScaleSdDefSlam(P, Q, o.sd_defslam);
  e.nr_slam = FitScaleNrSlam(P, Q, o.nr_slam);
  e.evaluated = e.rmse.ok && e.sd_defslam.ok && e.nr_slam.ok;
  Sim3 a;
  if (e.evaluated && AlignUmeyama(P, Q, true, &a)) {
    e.camera_ok = true;
    e.camera_offset_m = a.t.norm();
    e.camera_rot_deg = Eigen::AngleAxisd(a.R).angle() * 180 / M_PI;
  }
  return e;
}

namespace {
double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
const ScaleFit& Chosen(const FrameEvaluation& e, ScaleProtocol protocol) {
  if (protocol == ScaleProtocol::kSdDefSlam) return e.sd_defslam;
  if (protocol == ScaleProtocol::kNrSlam) return e.nr_slam;
  return e.rmse;
}
}  // namespace

// sequence.yaml's camera_path.lost_frames [begin, end), when the sequence has a lost stretch.
Status ReadLostFrames(const std::string& dir, std::optional<std::pair<int, int>>* lost) {
  lost->reset();
  const std::string path = dir + "/sequence.yaml";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status::Ok();
  try {
    const YAML::Node y = YAML::LoadFile(path);
    const YAML::Node l = y["camera_path"] ? y["camera_path"]["lost_frames"] : YAML::Node();
    if (!l) return Status::Ok();
    if (!l.IsSequence() || l.size() != 2)
      return Status::Error(path + ": camera_path.lost_frames must be [begin, end]");
    const int b = l[0].as<int>(), e = l[1].as<int>();
    if (b < 0 || e < b)
      return Status::Error(path + ": camera_path.lost_frames [" + std::to_string(b) + ", " +
                           std::to_string(e) + "] is not a range of frames");
    *lost = std::make_pair(b, e);
  } catch (const YAML::Exception& ex) {
    return Status::Error(path + ": " + ex.what());
  }
  return Status::Ok();
}

Status EvaluateRun(const SequenceReader& seq, const RunData& run, const EvaluateOptions& o,
                   EvaluationResult* r, const std::function<void(int, int)>& progress) {
  std::string why;
  if (!o.Check(&why)) return Status::Error(why);
  SDSLAM_RETURN_IF_ERROR(seq.RequireGroundTruth());
  const int n = seq.num_frames();
  *r = EvaluationResult();
  r->frames_total = n;
  for (const RunFrameRow& f : run.frames)
    if (f.frame < 0 || f.frame >= n)
      return Status::Error(run.dir + "/frames.csv: frame " + std::to_string(f.frame) +
                           " does not exist in " + seq.dir() + " (" + std::to_string(n) +
                           " frames)");
  std::map<int, std::vector<const RunPointRow*>> by_frame;
  for (const RunPointRow& p : run.points) {
    if (p.frame < 0 || p.frame >= n)
      return Status::Error(run.dir + "/points.csv: frame " + std::to_string(p.frame) +
                           " does not exist in " + seq.dir() + " (" + std::to_string(n) +
                           " frames)");
    by_frame[p.frame].push_back(&p);
  }

  // Per-frame fits.
  for (const auto& [frame, pts] : by_frame) {
    cv::Mat depth, mask;
    SDSLAM_RETURN_IF_ERROR(seq.LoadDepth(frame, &depth));
    SDSLAM_RETURN_IF_ERROR(seq.LoadMask(frame, &mask));
    PointList P, Q;
    for (const RunPointRow* p : pts) {
      Eigen::Vector3d q;
      // Points on tool pixels (the ground-truth mask): counted, never scored.
      ++r->points_total;
      if (!mask.empty()) {
        const int x = static_cast<int>(std::lround(p->uv.x())),
                  y = static_cast<int>(std::lround(p->uv.y()));
        if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uint8_t>(y, x) != 0)
          ++r->points_on_tools;
      }
      if (!std::isfinite(p->p_in_cam.squaredNorm())) continue;
      if (GroundTruthPointAt(seq.camera(), depth, mask, p->uv, o.depth_agreement, &q)) {
        P.push_back(p->p_in_cam);
        Q.push_back(q);
      }
    }
    FrameEvaluation e = EvaluateFrame(P, Q, o);
    e.frame = frame;
    e.n_points = static_cast<int>(pts.size());
    r->frames.push_back(e);
    if (progress) progress(static_cast<int>(r->frames.size()), static_cast<int>(by_frame.size()));
  }

  // Sequence figures.
  r->frames_with_points = static_cast<int>(r->frames.size());
  std::vector<double> scales;
  double sum_rmse = 0, sum_mean = 0, sum_nr = 0, sse_offset = 0, sse_rot = 0;
  int n_camera = 0;
  for (const FrameEvaluation& e : r->frames) {
    if (!e.evaluated) {
      ++r->frames_skipped_few_points;
      continue;
    }
    ++r->frames_evaluated;
    if (e.camera_ok) {
      sse_offset += e.camera_offset_m * e.camera_offset_m;
      sse_rot += e.camera_rot_deg * e.camera_rot_deg;
      ++n_camera;
    }
    sum_rmse += e.rmse.error_m;
    sum_mean += e.sd_defslam.error_m;
    sum_nr += e.nr_slam.error_m;
    scales.push_back(Chosen(e, o.protocol).scale);
  }
  if (r->frames_evaluated > 0) {
    r->rmse_mm = 1000 * sum_rmse / r->frames_evaluated;
    r->mean_error_mm = 1000 * sum_mean / r->frames_evaluated;
    r->nr_slam_rmse_mm = 1000 * sum_nr / r->frames_evaluated;
    const size_t k = std::min<size_t>(10, scales.size());
    const double first = MedianOf({scales.begin(), scales.begin() + k});
    const double last = MedianOf({scales.end() - k, scales.end()});
    r->scale_drift = last / first;
    r->scale_max_over_min = *std::max_element(scales.begin(), scales.end()) /
                            *std::min_element(scales.begin(), scales.end());
  }
  if (n_camera > 0) {
    r->camera_surface_rmse_mm = 1000 * std::sqrt(sse_offset / n_camera);
    r->camera_surface_rot_deg = std::sqrt(sse_rot / n_camera);
  }

  // Tracking: OK or RELOCALIZED over all sequence frames from the first initialised one.
  std::map<int, TrackingState> states;
  for (const RunFrameRow& f : run.frames) states[f.frame] = f.state;
  for (const auto& [frame, state] : states)
    if (state != TrackingState::kNotInitialized) {
      r->first_initialized_frame = frame;
      break;
    }
  if (r->first_initialized_frame >= 0) {
    int tracked = 0;
    for (const auto& [frame, state] : states)
      if (frame >= r->first_initialized_frame &&
          (state == TrackingState::kOk || state == TrackingState::kRelocalized))
        ++tracked;
    r->tracked_fraction = static_cast<double>(tracked) / (n - r->first_initialized_frame);
  }

  // A lost stretch of the sequence: how tracking came back after it.
  SDSLAM_RETURN_IF_ERROR(ReadLostFrames(seq.dir(), &r->lost_frames));
  if (r->lost_frames) {
    const auto [begin, end] = *r->lost_frames;
    int after = 0, tracked_after = 0;
    for (int frame = end; frame < n; ++frame) {
      ++after;
      const auto it = states.find(frame);
      if (it == states.end()) continue;
      const bool ok = it->second == TrackingState::kOk || it->second == TrackingState::kRelocalized;
      tracked_after += ok;
      if (ok && !r->recovered_after_frames) {
        r->recovered_after_frames = frame - end;
        r->recovered_state = TrackingStateName(it->second);
      }
    }
    if (after > 0) r->tracked_fraction_after_return = static_cast<double>(tracked_after) / after;
    double sum_before = 0, sum_after = 0;
    int n_before = 0, n_after = 0;
    for (const FrameEvaluation& e : r->frames) {
      if (!e.evaluated) continue;
      if (e.frame < begin) {
        sum_before += e.rmse.error_m;
        ++n_before;
      } else if (e.frame >= end) {
        sum_after += e.rmse.error_m;
        ++n_after;
      }
    }
    if (n_before) r->rmse_mm_before_loss = 1000 * sum_before / n_before;
    if (n_after) r->rmse_mm_after_return = 1000 * sum_after / n_after;
  }

  // Trajectory: Sim(3) alignment of the estimated camera centres to the true ones.
  if (!run.trajectory.empty()) {
    std::vector<StampedPose> gt;
    SDSLAM_RETURN_IF_ERROR(seq.LoadPoses(&gt));
    const std::vector<double>& times = seq.times();
    std::vector<Eigen::Vector3d> est, truth;
    for (const StampedPose& p : run.trajectory) {
      const auto it = std::lower_bound(times.begin(), times.end(), p.timestamp);
      int best = -1;
      double best_dt = o.ate_max_time_diff;
      for (auto c : {it, it == times.begin() ? it : it - 1}) {
        if (c == times.end()) continue;
        const double dt = std::abs(*c - p.timestamp);
        if (dt <= best_dt) {
          best_dt = dt;
          best = static_cast<int>(c - times.begin());
        }
      }
      if (best < 0) continue;
      est.push_back(p.world_from_cam.translation);
      truth.push_back(gt[best].world_from_cam.translation);
    }
    Sim3 s;
    if (AlignUmeyama(est, truth, true, &s)) {
      double sse = 0;
      for (size_t i = 0; i < est.size(); ++i) sse += (s * est[i] - truth[i]).squaredNorm();
      r->ate_rmse_mm = 1000 * std::sqrt(sse / est.size());
      r->ate_frames = static_cast<int>(est.size());
      r->ate_scale = s.scale;
      r->ate_alignment = s;
      double path = 0;  // the poses are in time order (trajectory.txt is)
      for (size_t i = 1; i < truth.size(); ++i) path += (truth[i] - truth[i - 1]).norm();
      r->true_path_length_mm = 1000 * path;
    }
  }
  return EvaluateTrackDrift(seq, run, &r->tracks);
}

std::string FormatFramesEvalCsv(const EvaluationResult& r) {
  std::string s =
      "frame,n_points,n_usable,evaluated,scale_rmse,error_rmse_m,scale_sd_defslam,error_sd_defslam_"
      "m,"
      "inliers_sd_defslam,scale_nr_slam,error_nr_slam_m,kept_nr_slam,camera_offset_m,camera_rot_"
      "deg,track_observations,track_error_px_median,track_off_4px_fraction\n";
  for (const FrameEvaluation& e : r.frames) {
    s += std::to_string(e.frame);
    s += ',';
    s += std::to_string(e.n_points);
    s += ',';
    s += std::to_string(e.n_usable);
    s += e.evaluated ? ",1" : ",0";
    for (const ScaleFit* f : {&e.rmse, &e.sd_defslam, &e.nr_slam}) {
      s += ',';
      if (f->ok) s += FormatDouble(f->scale, 9);
      s += ',';
      if (f->ok) s += FormatDouble(f->error_m, 9);
      if (f != &e.rmse) {
        s += ',';
        s += std::to_string(f->n_inliers);
      }
    }
    s += ',';
    if (e.camera_ok) s += FormatDouble(e.camera_offset_m, 9);
    s += ',';
    if (e.camera_ok) s += FormatDouble(e.camera_rot_deg, 9);
    const auto t = r.tracks.frames.find(e.frame);
    if (t != r.tracks.frames.end()) {
      s += ',' + std::to_string(t->second.observations) + ',' +
           FormatDouble(t->second.median_px, 6) + ',' + FormatDouble(t->second.off_4px_fraction, 6);
    } else {
      s += r.tracks.available ? ",0,," : ",,,";
    }
    s += '\n';
  }
  return s;
}

std::string FormatMetricsJson(const EvaluationResult& r, const EvaluateOptions& o,
                              const std::string& run_dir, const std::string& sequence_dir) {
  JsonWriter j;
  j.Value("format_version", kFormatVersion);
  j.Value("run", run_dir);
  j.Value("sequence", sequence_dir);
  j.Value("protocol", ScaleProtocolName(o.protocol));
  // No frame evaluated: no error and no drift (null), never a perfect 0.
  auto scored = [&](double v) {
    return r.frames_evaluated > 0 ? std::optional<double>(v) : std::nullopt;
  };
  j.Value("rmse_mm", scored(r.rmse_mm));
  j.Value("mean_error_mm", scored(r.mean_error_mm));
  j.Value("nr_slam_rmse_mm", scored(r.nr_slam_rmse_mm));
  j.Value("scale_drift", scored(r.scale_drift));
  j.Value("scale_max_over_min", scored(r.scale_max_over_min));
  j.Value("frames_evaluated", r.frames_evaluated);
  j.Value("frames_total", r.frames_total);
  j.Value("frames_with_points", r.frames_with_points);
  j.Value("frames_skipped_few_points", r.frames_skipped_few_points);
  j.Value("tracked_fraction", r.tracked_fraction);
  j.Value("first_initialized_frame", r.first_initialized_frame);
  j.Value("ate_rmse_mm", r.ate_rmse_mm);
  j.Value("ate_frames", r.ate_frames);
  j.Value("ate_scale", r.ate_frames ? std::optional<double>(r.ate_scale) : std::nullopt);
  j.Value("true_path_length_mm", r.true_path_length_mm);
  j.Value("ate_percent_of_path",
          r.ate_rmse_mm && r.true_path_length_mm && *r.true_path_length_mm > 0
              ? std::optional<double>(100 * *r.ate_rmse_mm / *r.true_path_length_mm)
              : std::nullopt);
  j.Value("camera_surface_rmse_mm", r.camera_surface_rmse_mm);
  j.Value("camera_surface_rot_deg", r.camera_surface_rot_deg);
  j.Value("points_total", r.points_total);
  j.Value("tool_point_fraction",
          r.points_total > 0
              ? std::optional<double>(static_cast<double>(r.points_on_tools) / r.points_total)
              : std::nullopt);
  j.Value("lost_frame_begin",
          r.lost_frames ? std::optional<double>(r.lost_frames->first) : std::nullopt);
  j.Value("lost_frame_end",
          r.lost_frames ? std::optional<double>(r.lost_frames->second) : std::nullopt);
  j.Value("recovered_after_frames", r.recovered_after_frames
                                        ? std::optional<double>(*r.recovered_after_frames)
                                        : std::nullopt);
  if (r.recovered_after_frames) j.Value("recovered_state", r.recovered_state);
  j.Value("tracked_fraction_after_return", r.tracked_fraction_after_return);
  j.Value("rmse_mm_before_loss", r.rmse_mm_before_loss);
  j.Value("rmse_mm_after_return", r.rmse_mm_after_return);
  j.Value("track_points",
          r.tracks.available ? std::optional<double>(r.tracks.points) : std::nullopt);
  j.Value("track_points_skipped",
          r.tracks.available ? std::optional<double>(r.tracks.points_skipped) : std::nullopt);
  j.Value("track_observations",
          r.tracks.available ? std::optional<double>(r.tracks.observations) : std::nullopt);
  j.Value("track_error_px_median", r.tracks.median_px);
  j.Value("track_error_px_p90", r.tracks.p90_px);
  j.Value("track_off_4px_fraction", r.tracks.off_4px_fraction);
  j.Value("min_points", o.min_points);
  j.BeginObject("parameters");
  j.Value("min_points", o.min_points);
  j.Value("depth_agreement", o.depth_agreement);
  j.Value("scale_drift_window_frames", 10);
  j.Value("ate_alignment", "sim3 (Umeyama), camera centres, poses matched by timestamp");
  j.Value("ate_max_time_diff_s", o.ate_max_time_diff);
  j.Value(
      "camera_surface",
      "per evaluated frame: Umeyama similarity of the estimated points onto the true ones (camera "
      "frames); the camera's offset is its translation, RMS over frames");
  j.Value("tracks",
          "each point's first observation cast onto the true mesh of its frame (a material "
          "point); every later observation against where the truth moves it, pixels; off: more "
          "than 4 px");
  j.BeginObject("rmse");
  j.Value("scale", "least squares over all points, 3D");
  j.Value("error", "RMS of |Q - sP| per frame, mean over frames");
  j.EndObject();
  j.BeginObject("sd-defslam");
  j.Value("scale", "LMedS over hypotheses z(Q)/z(P), then depth least squares over inliers");
  j.Value("inlier_sigmas", o.sd_defslam.inlier_sigmas);
  j.Value("max_hypotheses", o.sd_defslam.max_hypotheses);
  j.Value("error", "mean of |Q - sP| over all points per frame, mean over frames");
  j.EndObject();
  j.BeginObject("nr-slam");
  j.Value("scale", "depth residuals, IQR rejection, best fraction, Gauss-Newton");
  j.Value("iqr_factor", o.nr_slam.iqr_factor);
  j.Value("keep_fraction", o.nr_slam.keep_fraction);
  j.Value("iterations", o.nr_slam.iterations);
  j.Value("error", "RMS of the kept points' |Q - sP| per frame, mean over frames");
  j.EndObject();
  j.EndObject();
  return j.str();
}

}  // namespace sdslam
