#include "slam/system/mapping_job.h"

#include <limits>
#include <unordered_map>

namespace sdslam {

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
  return job;
}

}  // namespace sdslam
