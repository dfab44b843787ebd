#include "slam/system/initializer.h"

namespace sdslam {

ReplaySummary ReplayInitialFrames(const InitBuffer& buffer, const Camera& camera,
                                  const Rigid3d& start, const SftOptions& sft, int min_inliers,
                                  DeformableMap* map) {
  ReplaySummary r;
  r.cam_from_world = start;
  r.ok = true;
  const Embedding& emb = map->embedding();
  if (buffer.empty() && !map->keyframes().empty()) {
    const KeyFrame& kf = map->keyframes()[0];
    for (size_t i = 0; i < kf.ids.size(); ++i)
      if (emb.slot(kf.ids[i]) >= 0) r.observations.push_back({emb.slot(kf.ids[i]), kf.uv[i]});
    r.inlier.assign(r.observations.size(), true);
  }
  for (size_t f = 0; f < buffer.frames.size(); ++f) {
    r.observations.clear();
    for (const auto& [id, uv] : buffer.observations[f])
      if (emb.slot(id) >= 0) r.observations.push_back({emb.slot(id), uv});
    Rigid3d T = r.cam_from_world;
    MatrixX3d X = map->nodes();
    const SftSummary s = OptimizeFrame(map->tmpl(), emb.points(), r.observations, camera,
                                       r.cam_from_world, sft, &T, &X, &r.inlier);
    r.ok = s.ok && s.inliers >= min_inliers;
    if (r.ok) {
      ++r.frames_ok;
      r.cost_sum += s.final_cost;
      r.rms_px_sum += s.rms_reprojection_px;
      r.inliers_sum += s.inliers;
      r.observations_sum += s.observations;
      r.cam_from_world = T;
      map->set_nodes(std::move(X));
    }
    for (KeyFrame& kf : map->keyframes())
      if (kf.frame == buffer.frames[f]) kf.cam_from_world = r.cam_from_world;
  }
  return r;
}

}  // namespace sdslam
