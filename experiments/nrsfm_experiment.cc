#include "experiments/nrsfm_experiment.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/random.h"
#include "experiments/track_surface.h"

namespace sdslam {

bool NrsfmExperimentOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (keyframes.size() < 3) return fail("NRSfM needs at least 3 keyframes");
  if (!(noise_px >= 0)) return fail("noise must be >= 0");
  if (template_grid < 2 || template_grid > 100) return fail("template grid out of range 2..100");
  return warp.Check(why) && nrsfm.Check(why) && sfn.Check(why);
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
  *r = NrsfmExperimentResult();
  r->points = static_cast<int>(obs.size());
  if (r->points < std::max(o.warp.min_points, o.sfn.min_points)) {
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
  ViewsNrsfm vn;
  const bool solved = NormalsFromViews(x0, views, cam.fx, o.warp, o.nrsfm, &vn);
  r->warp_rms_px = vn.warp_rms_px;
  r->solved = vn.summary.solved;
  if (!solved) {
    r->message = vn.failed_view >= 0 ? "warp to keyframe " + std::to_string(o.keyframes[vn.failed_view + 1]) +
                                           " failed: " + vn.message
                                     : vn.message;
    return Status::Ok();
  }
  const std::vector<NrsfmPoint>& normals = vn.normals;
  // Against the truth: normals and (after the best scale) depths in the first keyframe.
  std::vector<double> err;
  std::vector<Eigen::Vector2d> pts, ks;
  std::vector<double> true_depth;
  const Rigid3d cam0_from_world = surface.poses[o.keyframes[0]].world_from_cam.Inverse();
  for (size_t p = 0; p < ids.size(); ++p) {
    if (!normals[p].ok) continue;
    Eigen::Vector3d n;
    if (!surface.NormalInCamera(ids[p], o.keyframes[0], &n)) continue;
    err.push_back(std::acos(std::clamp(normals[p].normal.dot(n), -1.0, 1.0)) * 180 / M_PI);
    pts.push_back(x0[p]);
    ks.push_back(normals[p].k);
    true_depth.push_back((cam0_from_world * at[{o.keyframes[0], ids[p]}]->p_in_world).z());
  }
  if (err.size() < static_cast<size_t>(o.sfn.min_points)) {
    r->message = "too few points solved by NRSfM (" + std::to_string(err.size()) + ")";
    return Status::Ok();
  }
  std::sort(err.begin(), err.end());
  r->median_normal_error_deg = err[err.size() / 2];
  r->p90_normal_error_deg = err[err.size() * 9 / 10];
  DepthSurface depth;
  const ShapeFromNormalsSummary ss = depth.Fit(pts, ks, {}, o.sfn);
  if (!ss.ok) {
    r->message = ss.message;
    return Status::Ok();
  }
  double num = 0, den = 0, mean = 0;
  for (size_t p = 0; p < pts.size(); ++p) {
    num += depth.Depth(pts[p]) * true_depth[p];
    den += depth.Depth(pts[p]) * depth.Depth(pts[p]);
    mean += true_depth[p];
  }
  const double scale = num / den;
  double sse = 0;
  for (size_t p = 0; p < pts.size(); ++p)
    sse += std::pow(scale * depth.Depth(pts[p]) - true_depth[p], 2);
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
