// The initialisation's replay (docs/system.md): the frames tracked with LK alone
// before the first template existed are buffered; once the template is made from the first
// keyframes, they are replayed through the deformable optimisation, in order, to bring the
// pose and the shape from the first keyframe to the current frame.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/rigid3.h"
#include "slam/deformation/sft_optimizer.h"
#include "slam/system/deformable_map.h"

namespace sdslam {

// The frames after the first keyframe: per frame, the tracked points and where.
struct InitBuffer {
  std::vector<int> frames;
  std::vector<std::vector<std::pair<PointId, Eigen::Vector2d>>> observations;
  void Add(int frame, std::vector<std::pair<PointId, Eigen::Vector2d>> seen) {
    frames.push_back(frame);
    observations.push_back(std::move(seen));
  }
  void Clear() {
    frames.clear();
    observations.clear();
  }
  bool empty() const { return frames.empty(); }
};

struct ReplaySummary {
  bool ok = false;         // the last frame's optimisation kept at least `min_inliers`
  Rigid3d cam_from_world;  // after the last frame that succeeded (the start if none did)
  // The last frame's observations of the template and which were inliers.
  std::vector<SftObservation> observations;
  std::vector<bool> inlier;
  // Over the replayed frames that succeeded: the optimiser's final costs, reprojection RMS
  // over the inliers (px), inliers and observations.
  int frames_ok = 0;
  double cost_sum = 0, rms_px_sum = 0;
  long inliers_sum = 0, observations_sum = 0;
  double mean_rms_px() const { return frames_ok ? rms_px_sum / frames_ok : 0; }
  double inlier_share() const {
    return observations_sum ? static_cast<double>(inliers_sum) / observations_sum : 0;
  }
};

// Replays `buffer` on the map's template from `start` (the first keyframe's pose): each frame
// is optimised from the previous one's solution; a frame that fails keeps the previous
// solution. The map's nodes end at the last success, and every keyframe of a replayed frame
// takes that frame's pose. With an empty buffer (the plane start at the first keyframe), the
// first keyframe's own observations, all inliers.
ReplaySummary ReplayInitialFrames(const InitBuffer& buffer, const Camera& camera,
                                  const Rigid3d& start, const SftOptions& sft, int min_inliers,
                                  DeformableMap* map);

}  // namespace sdslam
