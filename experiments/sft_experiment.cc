#include "experiments/sft_experiment.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/check.h"
#include "core/image.h"
#include "core/metrics/sim3.h"
#include "core/random.h"
#include "eval/evaluate.h"
#include "io/atomic_file.h"
#include "io/ply_io.h"

#include "experiments/lk_seeds.h"
#include "slam/deformation/sft_references.h"
#include "slam/photometric/lk_tracker.h"
#include "slam/system/mapper.h"

namespace sdslam {

bool SftExperimentOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (template_kind != "truth" && template_kind != "plane")
    return fail("template must be truth or plane, not '" + template_kind + "'");
  if (correspondences != "gt" && correspondences != "lk")
    return fail("correspondences must be gt or lk, not '" + correspondences + "'");
  if (grid < 3 || grid > 100) return fail("grid " + std::to_string(grid) + " out of range 3..100");
  if (!(noise_px >= 0)) return fail("noise must be >= 0");
  if (max_frames < 0) return fail("frames must be >= 0 (0: all frames)");
  if (!(outliers >= 0) || outliers > 0.9) return fail("outlier fraction out of range 0..0.9");
  if (!(outlier_min_px >= 0) || !(outlier_max_px >= outlier_min_px) || outlier_max_px > 1e4)
    return fail("outlier distances must satisfy 0 <= min <= max <= 1e4 px");
  if (max_points < 0 || (max_points > 0 && max_points < 10))
    return fail("max points must be 0 (all) or >= 10");
  if (!(predict_nodes >= 0 && predict_nodes <= 1)) return fail("predict_nodes must be in [0, 1]");
  return CheckNested(sft, "sft", why) && CheckNested(tracker, "tracker", why);
}

namespace {

struct Embedding {
  int track_id;
  EmbeddedPoint point;
};

// One frame's floor of the template (slam/deformation/sft_references.h) over the frame's
// visible embedded tracks.
struct FloorFit : TemplateFloor {
  std::vector<const TrackRow*> seen;   // the frame's visible embedded tracks
  std::vector<int> point;              // their embedded points
  std::vector<Eigen::Vector3d> truth;  // their true world positions
};

FloorFit FitFloor(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                  const std::map<int, int>& point_of_track,
                  const std::vector<const TrackRow*>& rows) {
  FloorFit fit;
  for (const TrackRow* t : rows) {
    auto it = point_of_track.find(t->track_id);
    if (!t->visible || it == point_of_track.end()) continue;
    fit.seen.push_back(t);
    fit.point.push_back(it->second);
    fit.truth.push_back(t->p_in_world);
  }
  static_cast<TemplateFloor&>(fit) = FitTemplateToPoints(tmpl, points, fit.point, fit.truth);
  return fit;
}

}  // namespace

Status RunSftExperiment(const SequenceReader& seq, const SftExperimentOptions& o,
                        SftExperimentResult* r, const std::function<void(int, int)>& progress) {
  std::string why;
  if (!o.Check(&why)) return Status::Error(why);
  SDSLAM_RETURN_IF_ERROR(seq.RequireGroundTruth());
  const Camera& cam = seq.camera();
  std::vector<StampedPose> poses;
  SDSLAM_RETURN_IF_ERROR(seq.LoadPoses(&poses));
  std::vector<TrackRow> rows;
  SDSLAM_RETURN_IF_ERROR(seq.LoadTracks(&rows));
  const int n = o.max_frames > 0 ? std::min(o.max_frames, seq.num_frames()) : seq.num_frames();
  std::vector<std::vector<const TrackRow*>> by_frame(seq.num_frames());
  for (const TrackRow& t : rows)
    if (t.frame >= 0 && t.frame < seq.num_frames()) by_frame[t.frame].push_back(&t);

  // The template: a grid over the image region of the tracks visible at frame 0, lifted onto
  // the true surface with the ground-truth depth.
  std::vector<const TrackRow*> seeds;
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const TrackRow* t : by_frame[0])
    if (t->visible) {
      seeds.push_back(t);
      lo = lo.cwiseMin(t->uv);
      hi = hi.cwiseMax(t->uv);
    }
  if (seeds.size() < 10)
    return Status::Error(seq.dir() + ": fewer than 10 tracks visible in frame 0: no template");
  if (o.max_points > 0 && static_cast<int>(seeds.size()) > o.max_points) {
    std::vector<const TrackRow*> subset;
    for (int k = 0; k < o.max_points; ++k)
      subset.push_back(seeds[static_cast<size_t>(k) * seeds.size() / o.max_points]);
    seeds.swap(subset);
  }
  cv::Mat depth0, mask0;
  SDSLAM_RETURN_IF_ERROR(seq.LoadDepth(0, &depth0));
  SDSLAM_RETURN_IF_ERROR(seq.LoadMask(0, &mask0));
  const Rigid3d world_from_cam0 = poses[0].world_from_cam;
  double mean_depth = 0;
  for (const TrackRow* t : seeds) mean_depth += (world_from_cam0.Inverse() * t->p_in_world).z();
  mean_depth /= seeds.size();
  const int g = o.grid;
  const Eigen::Vector3d plane_centre = cam.Unproject(0.5 * (lo + hi), mean_depth);
  const Eigen::Vector3d plane_normal = TiltedPlaneNormal(o.plane_tilt_x_deg, o.plane_tilt_y_deg);
  TriangleMesh grid_mesh = MakeGridMesh(g, g, [&](double u, double v) {
    const Eigen::Vector2d uv(lo.x() + u * (hi.x() - lo.x()), lo.y() + v * (hi.y() - lo.y()));
    Eigen::Vector3d q;
    if (o.template_kind == "plane") {
      const Eigen::Vector3d ray = cam.Unproject(uv, 1.0);
      q = ray * (plane_normal.dot(plane_centre) / plane_normal.dot(ray));
    } else if (!GroundTruthPointAt(cam, depth0, mask0, uv, 0.02, &q)) {
      // A hole in the surface under this node: the depth of the nearest visible track.
      const TrackRow* best = seeds[0];
      for (const TrackRow* t : seeds)
        if ((t->uv - uv).squaredNorm() < (best->uv - uv).squaredNorm()) best = t;
      q = cam.Unproject(uv, (world_from_cam0.Inverse() * best->p_in_world).z());
    }
    return world_from_cam0 * q;
  });
  const Template tmpl = BuildTemplate(grid_mesh.V, grid_mesh.F, LaplacianWeights::kMeanValue);
  std::vector<Embedding> embedded;
  std::map<int, int> point_of_track;
  const Rigid3d cam0_from_world = world_from_cam0.Inverse();
  for (const TrackRow* t : seeds) {
    Embedding e;
    e.track_id = t->track_id;
    LocateOnGrid(
        g, g, {(t->uv.x() - lo.x()) / (hi.x() - lo.x()), (t->uv.y() - lo.y()) / (hi.y() - lo.y())},
        &e.point.face, &e.point.bary);
    // Exact on the template: the ray of the track's pixel meets the face's plane.
    const Eigen::Vector3d a =
        cam0_from_world * Eigen::Vector3d(grid_mesh.V.row(grid_mesh.F(e.point.face, 0)));
    const Eigen::Vector3d b =
        cam0_from_world * Eigen::Vector3d(grid_mesh.V.row(grid_mesh.F(e.point.face, 1)));
    const Eigen::Vector3d c =
        cam0_from_world * Eigen::Vector3d(grid_mesh.V.row(grid_mesh.F(e.point.face, 2)));
    Eigen::Vector3d bary;
    double s;
    if (RayPlaneHit(a, b, c, cam.Unproject(t->uv, 1.0), &bary, &s)) e.point.bary = bary;
    point_of_track[t->track_id] = static_cast<int>(embedded.size());
    embedded.push_back(e);
  }
  std::vector<EmbeddedPoint> points;
  for (const auto& e : embedded) points.push_back(e.point);
  r->embedded_points = static_cast<int>(points.size());
  r->rest = grid_mesh;

  // The LK tracker's patches, taken once from frame 0.
  LkSeeds lk;
  if (o.correspondences == "lk") {
    std::vector<Eigen::Vector2d> uv;
    for (const TrackRow* t : seeds) uv.push_back(t->uv);
    SDSLAM_RETURN_IF_ERROR(lk.Start(seq, 0, uv, o.tracker));
  }

  // The template's floor in every frame (diagnostics below; the oracle start).
  std::vector<FloorFit> floor(n);
  for (int f = 0; f < n; ++f) floor[f] = FitFloor(tmpl, points, point_of_track, by_frame[f]);

  Rng rng(o.seed * 7919 + 13);
  Rigid3d T = world_from_cam0.Inverse();
  MatrixX3d X = tmpl.V_rest;
  MatrixX3d X_before = X;  // the nodes one tracked frame earlier (predict_nodes)
  RunData& run = r->run;
  run = RunData();
  double ms_sum = 0, inlier_sum = 0;
  int optimised = 0;
  for (int f = 0; f < n; ++f) {
    if (f > 0)
      r->path_length_m +=
          (poses[f].world_from_cam.translation - poses[f - 1].world_from_cam.translation).norm();
    // Observations of the embedded points in this frame.
    std::vector<SftObservation> obs;
    if (f == 0) {
      for (size_t i = 0; i < embedded.size(); ++i)
        obs.push_back({static_cast<int>(i), seeds[i]->uv});
    } else if (o.correspondences == "gt") {
      for (const TrackRow* t : by_frame[f]) {
        auto it = point_of_track.find(t->track_id);
        if (!t->visible || it == point_of_track.end()) continue;
        Eigen::Vector2d uv = t->uv + o.noise_px * Eigen::Vector2d(rng.Gaussian(), rng.Gaussian());
        if (rng.Uniform() < o.outliers) {
          const double a = rng.Uniform(0, 2 * M_PI),
                       d = rng.Uniform(o.outlier_min_px, o.outlier_max_px);
          uv += d * Eigen::Vector2d(std::cos(a), std::sin(a));
        }
        obs.push_back({it->second, uv});
      }
    } else {
      SDSLAM_RETURN_IF_ERROR(lk.Track(seq, f));
      for (size_t i = 0; i < embedded.size(); ++i)
        if (lk.alive()[i]) obs.push_back({static_cast<int>(i), lk.uv()[i]});
    }
    RunFrameRow row;
    row.frame = f;
    row.timestamp = seq.times()[f];
    row.n_tracked = static_cast<int>(obs.size());
    row.n_map_points = static_cast<int>(embedded.size());
    std::vector<bool> inlier(obs.size(), true);
    if (f == 0) {
      row.state = TrackingState::kOk;
      row.keyframe = true;
      row.n_inliers = row.n_tracked;
    } else {
      Rigid3d estimate = T;
      MatrixX3d Xe = X + o.predict_nodes * (X - X_before);
      Rigid3d previous = T;
      if (o.oracle_start && floor[f].ok) {
        // Not tracking: every frame starts at the truth (the best nodes, the true pose, the
        // motion prior's previous pose the true one), so the result is the energy's own minimum.
        previous = poses[f - 1].world_from_cam.Inverse();
        estimate = poses[f].world_from_cam.Inverse();
        Xe = floor[f].X;
      }
      const SftSummary s =
          OptimizeFrame(tmpl, points, obs, cam, previous, o.sft, &estimate, &Xe, &inlier);
      row.ms_total = s.time_ms;
      ms_sum += s.time_ms;
      r->max_ms_per_frame = std::max(r->max_ms_per_frame, s.time_ms);
      ++optimised;
      if (s.ok) {
        r->restarted_frames += s.restarted;
        r->cost_sum += s.final_cost;
        T = estimate;
        X_before = X;
        X = Xe;
        row.state = TrackingState::kOk;
        row.n_inliers = s.inliers;
        inlier_sum += obs.empty() ? 0 : static_cast<double>(s.inliers) / obs.size();
      } else {
        row.state = TrackingState::kLost;
        ++r->lost_frames;
        std::fill(inlier.begin(), inlier.end(), false);
      }
    }
    run.frames.push_back(row);
    if (row.state == TrackingState::kOk) {
      run.trajectory.push_back({row.timestamp, T.Inverse()});
      for (size_t i = 0; i < obs.size(); ++i)
        if (inlier[i])
          run.points.push_back({f, embedded[obs[i].point].track_id, obs[i].uv,
                                T * PointOnMesh(tmpl.F, X, points[obs[i].point])});
    }
    if (progress) progress(f + 1, n);
  }
  r->final_mesh = grid_mesh;
  r->final_mesh.V = X;
  // The template's floor: no estimate of a frame can fit the true points better on this
  // template. The camera it allows: the frame's pose alone from observations with the run's pixel
  // noise, on the best nodes (in the truth's world frame, so no gauge or scale is left to align),
  // started at the true pose. And the gauge: the rigid motion that brings the frame's seen
  // points closest to where they are on the template at rest (where the optimiser's pull toward
  // rest holds it); cameras and surface moved together by it give the same images, so a perfect
  // estimator held that way reports the true camera moved by it.
  {
    double sum = 0, cam_sq = 0;
    int frames = 0, cam_frames = 0;
    std::vector<Eigen::Vector3d> gauge_cams, true_cams;
    Rng oracle_rng(o.seed * 104729 + 7);  // its own noise: the run's observations are unchanged
    for (int f = 0; f < n; ++f) {
      const FloorFit& fit = floor[f];
      if (!fit.ok) continue;
      sum += fit.rms_m;
      ++frames;
      Sim3 G;
      if (GaugeMotion(tmpl, points, fit.point, fit.truth, &G)) {
        gauge_cams.push_back(G * poses[f].world_from_cam.translation);
        true_cams.push_back(poses[f].world_from_cam.translation);
      }
      if (f == 0 || fit.seen.size() < 6) continue;
      std::vector<SftObservation> obs;
      for (size_t i = 0; i < fit.seen.size(); ++i)
        obs.push_back(
            {fit.point[i], fit.seen[i]->uv + o.noise_px * Eigen::Vector2d(oracle_rng.Gaussian(),
                                                                          oracle_rng.Gaussian())});
      Rigid3d pose = poses[f].world_from_cam.Inverse();
      if (!SolvePoseOnFixedNodes(tmpl, points, obs, fit.X, cam, &pose)) continue;
      cam_sq += (pose.Inverse().translation - poses[f].world_from_cam.translation).squaredNorm();
      ++cam_frames;
    }
    r->representation_rmse_mm = frames ? 1000 * sum / frames : 0;
    r->representation_camera_rmse_mm = cam_frames ? 1000 * std::sqrt(cam_sq / cam_frames) : 0;
    Sim3 A;
    if (gauge_cams.size() >= 3 && AlignUmeyama(gauge_cams, true_cams, true, &A)) {
      double sq = 0;
      for (size_t i = 0; i < gauge_cams.size(); ++i)
        sq += (A * gauge_cams[i] - true_cams[i]).squaredNorm();
      r->gauge_ate_mm = 1000 * std::sqrt(sq / gauge_cams.size());
    }
  }
  r->mean_ms_per_frame = optimised ? ms_sum / optimised : 0;
  r->mean_inlier_fraction = optimised ? inlier_sum / optimised : 0;
  return Status::Ok();
}

}  // namespace sdslam
