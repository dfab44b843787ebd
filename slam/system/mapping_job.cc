#include "slam/system/mapping_job.h"

#include <algorithm>
#include <limits>
#include <unordered_map>

namespace sdslam {

namespace {

// The window adjustment's part of the job: the last keyframes made under the active template
// (with its estimate stored), up to and including `kf_index`, and their observations of the
// template's points.
void AddWindow(const DeformableMap& map, int kf_index, const MappingJobContext& c,
               MappingJob* job) {
  const std::vector<KeyFrame>& keyframes = map.keyframes();
  const int active = map.active_template();
  const Embedding& emb = map.embedding();
  std::vector<int> window;
  for (int j = kf_index; j >= 0 && static_cast<int>(window.size()) < c.window_keyframes; --j) {
    const KeyFrame& kf = keyframes[j];
    if (kf.template_index != active || kf.nodes.rows() != map.tmpl().num_nodes()) break;
    window.push_back(j);
  }
  if (window.size() < 2) return;
  if (c.window_first_keyframes > 0) {
    int made = 0;  // the active template's keyframes up to this one
    for (int j = 0; j <= kf_index; ++j) made += keyframes[j].template_index == active;
    if (made > c.window_first_keyframes) return;
  }
  std::reverse(window.begin(), window.end());
  job->window_template = active;
  job->window_tmpl = map.tmpl();
  job->window_points = emb.points();
  for (int s = 0; s < emb.size(); ++s) job->window_point_ids.push_back(Index(emb.id(s)));
  job->window_keyframes = window;
  for (int j : window) {
    const KeyFrame& kf = keyframes[j];
    WindowBaView v;
    v.cam_from_world = kf.cam_from_world;
    v.nodes = kf.nodes;
    for (size_t i = 0; i < kf.ids.size(); ++i) {
      const int slot = emb.slot(kf.ids[i]);
      if (slot < 0) continue;
      v.points.push_back(slot);
      v.uv.push_back(kf.uv[i]);
    }
    job->window_views.push_back(std::move(v));
  }
}

}  // namespace

MappingJob MakeMappingJob(const DeformableMap& map, int kf_index, bool initial,
                          const MappingJobContext& c) {
  const std::vector<KeyFrame>& keyframes = map.keyframes();
  const KeyFrame& kf = keyframes[kf_index];
  MappingJob job;
  job.keyframe = kf_index;
  job.frame = kf.frame;
  job.initial = initial;
  job.plane_depth = c.plane_depth;
  job.plane_start = c.generation > 0;
  job.generation = c.generation;
  job.cam_from_world = kf.cam_from_world;
  job.camera = c.camera;
  job.map_inlier_fraction = c.map_inlier_fraction;
  for (size_t i = 0; i < kf.ids.size(); ++i) {
    job.ids.push_back(Index(kf.ids[i]));
    job.x.push_back(c.camera.PixelToNormalized(kf.uv[i]));
    const MapPoint& p = map.point(kf.ids[i]);
    const bool has = !initial && p.embedded && map.embedding().slot(p.id) >= 0;
    job.has_map.push_back(has);
    job.map_in_cam.push_back(has ? Eigen::Vector3d(kf.cam_from_world * map.PointInWorld(p.emb))
                                 : Eigen::Vector3d::Zero());
  }
  if (!initial && map.has_template()) {
    job.map_faces = map.faces();
    job.map_nodes_in_cam = map.NodesInCamera(kf.cam_from_world);
    job.map_rest_in_world = map.tmpl().V_rest;
    std::vector<char> seen(map.points().size(), 0);
    for (PointId id : kf.ids) seen[Index(id)] = 1;
    const Embedding& emb = map.embedding();
    for (int e = 0; e < emb.size(); ++e) {
      const MapPoint& p = map.point(emb.id(e));
      if (seen[Index(p.id)] || !p.alive()) continue;
      const Eigen::Vector3d pc = kf.cam_from_world * map.PointInWorld(p.emb);
      if (!(pc.z() > 0)) continue;
      job.untracked_ids.push_back(Index(p.id));
      job.untracked_in_cam.push_back(pc);
    }
  }
  // Covisible keyframes, most recent first (for the first template: the later ones).
  std::vector<int> order;
  if (initial)
    for (int j = 1; j < static_cast<int>(keyframes.size()); ++j) order.push_back(j);
  else
    for (int j = kf_index - 1, last = kf.frame;
         j >= 0 && static_cast<int>(order.size()) < 2 * c.covisible_keyframes; --j)
      if (last - keyframes[j].frame >= c.covisible_min_gap) {
        order.push_back(j);
        last = keyframes[j].frame;
      }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int j : order) {
    std::unordered_map<long, Eigen::Vector2d> at;
    for (size_t i = 0; i < keyframes[j].ids.size(); ++i)
      at[Index(keyframes[j].ids[i])] = keyframes[j].uv[i];
    std::vector<Eigen::Vector2d> xs;
    for (PointId id : kf.ids) {
      auto it = at.find(Index(id));
      xs.push_back(it == at.end() ? Eigen::Vector2d(nan, nan)
                                  : c.camera.PixelToNormalized(it->second));
    }
    job.others.push_back(std::move(xs));
  }
  if (!initial && c.window_keyframes > 0 && map.has_template()) AddWindow(map, kf_index, c, &job);
  return job;
}

}  // namespace sdslam
