#include "experiments/nrsfm_experiment.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/check.h"
#include "core/random.h"
#include "experiments/lk_seeds.h"
#include "experiments/track_surface.h"

namespace sdslam {

bool NrsfmExperimentOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (keyframes.size() < 3) return fail("NRSfM needs at least 3 keyframes");
  if (correspondences != "gt" && correspondences != "lk")
    return fail("correspondences must be gt or lk, not '" + correspondences + "'");
  if (correspondences == "lk")
    for (size_t i = 1; i < keyframes.size(); ++i)
      if (keyframes[i] <= keyframes[i - 1])
        return fail(
            "with tracked correspondences the keyframes must increase (the first is tracked "
            "forward)");
  if (!(noise_px >= 0)) return fail("noise must be >= 0");
  if (template_grid < 2 || template_grid > 100) return fail("template grid out of range 2..100");
  if (steps.refine_tilt_starts < 0 || steps.refine_tilt_starts > 16)
    return fail("refine_tilt_starts must be in 0..16");
  if (!(steps.refine_tilt_deg > 0 && steps.refine_tilt_deg < 60))
    return fail("refine_tilt_deg must be in (0, 60)");
  if (!(steps.refine_tilt_min_gain >= 0 && steps.refine_tilt_min_gain < 1))
    return fail("refine_tilt_min_gain must be in [0, 1)");
  if (!(steps.refine_tilt_max_spread > 1)) return fail("refine_tilt_max_spread must be > 1");
  return CheckNested(steps.warp, "warp", why) && CheckNested(steps.nrsfm, "nrsfm", why) &&
         CheckNested(steps.sfn, "sfn", why) && CheckNested(steps.iso, "iso", why);
}

Status RunNrsfmExperiment(const SequenceReader& seq, const NrsfmExperimentOptions& o,
                          NrsfmExperimentResult* r) {
  std::string why;
  if (!o.Check(&why)) return Status::Error(why);
  SDSLAM_RETURN_IF_ERROR(seq.RequireGroundTruth());
  for (int k : o.keyframes)
    if (k < 0 || k >= seq.num_frames())
      return Status::Error("keyframe " + std::to_string(k) + " does not exist in " + seq.dir() +
                           " (" + std::to_string(seq.num_frames()) + " frames)");
  std::vector<TrackRow> rows;
  SDSLAM_RETURN_IF_ERROR(seq.LoadTracks(&rows));
  int num_tracks = 0;
  for (const TrackRow& t : rows) num_tracks = std::max(num_tracks, t.track_id + 1);
  TrackSurface surface;
  SDSLAM_RETURN_IF_ERROR(LoadTrackSurface(seq, rows, num_tracks, &surface));
  const Camera& cam = seq.camera();
  // Observations (normalised coordinates, with optional pixel noise) of the tracks visible in
  // every keyframe.
  Rng rng(o.seed * 31 + 7);
  std::map<int, std::vector<Eigen::Vector2d>> obs;  // track -> per keyframe
  std::map<int, int> seen;
  std::map<std::pair<int, int>, const TrackRow*> at;
  for (const TrackRow& t : rows) at[{t.frame, t.track_id}] = &t;
  for (int id = 0; id < num_tracks; ++id) {
    std::vector<Eigen::Vector2d> x;
    for (int k : o.keyframes) {
      auto it = at.find({k, id});
      if (it == at.end() || !it->second->visible) break;
      const Eigen::Vector2d uv =
          it->second->uv + o.noise_px * Eigen::Vector2d(rng.Gaussian(), rng.Gaussian());
      x.push_back(cam.PixelToNormalized(uv));
    }
    if (x.size() == o.keyframes.size()) obs[id] = x;
  }
  double lk_rms_px = 0;
  if (o.correspondences == "lk") {
    // The tracks visible in the reference keyframe, seeded there with their true pixels and
    // tracked frame by frame to the last keyframe; kept when alive at every keyframe.
    std::vector<int> seed_ids;
    std::vector<Eigen::Vector2d> seeds;
    for (const TrackRow& t : rows)
      if (t.frame == o.keyframes[0] && t.visible) {
        seed_ids.push_back(t.track_id);
        seeds.push_back(t.uv);
      }
    LkSeeds lk;
    SDSLAM_RETURN_IF_ERROR(lk.Start(seq, o.keyframes[0], seeds, o.tracker));
    std::vector<std::vector<Eigen::Vector2d>> x(seeds.size());
    for (size_t i = 0; i < seeds.size(); ++i) x[i].push_back(cam.PixelToNormalized(seeds[i]));
    for (int f = o.keyframes[0] + 1; f <= o.keyframes.back(); ++f) {
      SDSLAM_RETURN_IF_ERROR(lk.Track(seq, f));
      if (std::find(o.keyframes.begin(), o.keyframes.end(), f) == o.keyframes.end()) continue;
      for (size_t i = 0; i < seeds.size(); ++i)
        if (lk.alive()[i]) x[i].push_back(cam.PixelToNormalized(lk.uv()[i]));
    }
    obs.clear();
    double sse = 0;
    int n = 0;
    for (size_t i = 0; i < seeds.size(); ++i)
      if (lk.alive()[i] && x[i].size() == o.keyframes.size()) {
        obs[seed_ids[i]] = x[i];
        for (size_t k = 1; k < o.keyframes.size(); ++k) {
          auto it = at.find({o.keyframes[k], seed_ids[i]});
          if (it == at.end() || !it->second->visible) continue;
          sse += (cam.Project(Eigen::Vector3d(x[i][k].x(), x[i][k].y(), 1)) - it->second->uv)
                     .squaredNorm();
          ++n;
        }
      }
    lk_rms_px = n > 0 ? std::sqrt(sse / n) : 0.0;
  }
  *r = NrsfmExperimentResult();
  r->points = static_cast<int>(obs.size());
  r->correspondence_rms_px = lk_rms_px;
  if (r->points < std::max(o.steps.warp.min_points, o.steps.sfn.min_points)) {
    r->message = "too few tracks visible in all keyframes (" + std::to_string(r->points) + ")";
    return Status::Ok();
  }
  std::vector<int> ids;
  std::vector<Eigen::Vector2d> x0;
  for (const auto& [id, x] : obs) {
    ids.push_back(id);
    x0.push_back(x[0]);
  }
  // Warps from the first keyframe to the others, then NRSfM.
  std::vector<std::vector<Eigen::Vector2d>> views(o.keyframes.size() - 1);
  for (const auto& [id, x] : obs)
    for (size_t j = 1; j < o.keyframes.size(); ++j) views[j - 1].push_back(x[j]);
  ViewsSurface vs;
  const bool ok = SurfaceFromViews(x0, views, cam.fx, o.steps, &vs);
  const ViewsNrsfm& vn = vs.nrsfm;
  r->warp_rms_px = vn.warp_rms_px;
  r->nrsfm_solved = vn.summary.solved;
  r->solved = vs.used_points;
  r->iso = vs.iso;
  r->refined_from_nrsfm = vs.refined_from_nrsfm;
  r->refine_start = vs.refine_start;
  r->refine_ms = vs.refine_ms;
  // The truth in the first keyframe: normals and depths.
  const size_t n = ids.size();
  std::vector<Eigen::Vector3d> true_normal(n);
  std::vector<bool> has_truth(n);
  std::vector<double> true_depth(n);
  const Rigid3d cam0_from_world = surface.poses[o.keyframes[0]].world_from_cam.Inverse();
  for (size_t p = 0; p < n; ++p) {
    has_truth[p] = surface.NormalInCamera(ids[p], o.keyframes[0], &true_normal[p]);
    true_depth[p] = (cam0_from_world * at[{o.keyframes[0], ids[p]}]->p_in_world).z();
  }
  auto angle_deg = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180 / M_PI;
  };
  // The infinitesimal-planarity normals alone, reported beside the final ones.
  std::vector<double> ip_err;
  for (size_t p = 0; p < vn.normals.size(); ++p)
    if (vn.normals[p].ok && has_truth[p])
      ip_err.push_back(angle_deg(vn.normals[p].normal, true_normal[p]));
  if (!ip_err.empty()) {
    std::nth_element(ip_err.begin(), ip_err.begin() + ip_err.size() / 2, ip_err.end());
    r->nrsfm_median_normal_error_deg = ip_err[ip_err.size() / 2];
  }
  if (!ok) {
    r->message = vn.failed_view >= 0
                     ? "warp to keyframe " + std::to_string(o.keyframes[vn.failed_view + 1]) +
                           " failed: " + vs.message
                     : vs.message;
    return Status::Ok();
  }
  // The final normals: NRSfM's own, or the refined surface's.
  const DepthSurface& depth = vs.surface;
  std::vector<Eigen::Vector2d> pts;
  std::vector<Eigen::Vector3d> estimated_normal;
  std::vector<size_t> which;
  for (size_t p = 0; p < n; ++p)
    if (vs.point_ok[p]) {
      which.push_back(p);
      estimated_normal.push_back(vs.refined ? NormalFromK(x0[p], depth.K(x0[p]))
                                            : vn.normals[p].normal);
    }
  std::vector<double> err;
  for (size_t q = 0; q < which.size(); ++q) {
    const size_t p = which[q];
    pts.push_back(x0[p]);
    if (has_truth[p]) err.push_back(angle_deg(estimated_normal[q], true_normal[p]));
  }
  if (err.size() < static_cast<size_t>(o.steps.sfn.min_points)) {
    r->message = "too few points with a surface (" + std::to_string(err.size()) + ")";
    return Status::Ok();
  }
  std::sort(err.begin(), err.end());
  r->median_normal_error_deg = err[err.size() / 2];
  r->p90_normal_error_deg = err[err.size() * 9 / 10];
  double num = 0, den = 0, mean = 0;
  for (size_t q = 0; q < which.size(); ++q) {
    const double d = depth.Depth(pts[q]), t = true_depth[which[q]];
    num += d * t;
    den += d * d;
    mean += t;
  }
  const double scale = num / den;
  double sse = 0;
  for (size_t q = 0; q < which.size(); ++q)
    sse += std::pow(scale * depth.Depth(pts[q]) - true_depth[which[q]], 2);
  r->depth_rmse_percent = 100 * std::sqrt(sse / pts.size()) / (mean / pts.size());
  // The template: a regular grid over the points' region, lifted by the depth surface.
  Eigen::Vector2d lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  r->template_mesh = MakeGridMesh(o.template_grid, o.template_grid, [&](double u, double v) {
    return depth.Point({lo.x() + u * (hi.x() - lo.x()), lo.y() + v * (hi.y() - lo.y())});
  });
  r->ok = true;
  return Status::Ok();
}

}  // namespace sdslam
