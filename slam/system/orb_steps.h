// The two data-association steps of the DefSLAM baseline (`--mode defslam`, docs/system.md):
// the same places in the frame as the photometric steps of tracking_steps.h, with ORB
// features matched by projection (slam/features/orb_matcher.h) instead of patches tracked by
// LK. Step 1: the points tracked in the last frame, projected with the last estimate; step 2:
// the template's other points in view, projected with step 1's estimate. Each sets
// `MapPoint::feature` to the matched feature and marks it in `taken`.
#pragma once

#include <vector>

#include "core/camera.h"
#include "core/rigid3.h"
#include "slam/features/orb_matcher.h"
#include "slam/system/deformable_map.h"
#include "slam/system/options.h"
#include "slam/system/tracking_steps.h"

namespace sdslam {

// Step 1. Embedded points are predicted by projecting their position on (cam_from_world, the
// map's current nodes); the others at their last position. Points not matched stop being
// tracked. Returns the points matched.
int MatchFrameToFrame(const DefslamOptions& options, const OrbFeatures& features,
                      const TrackingImage& image, const Rigid3d& cam_from_world, DeformableMap* map,
                      std::vector<char>* taken);

// Step 2: the local map (the template's points in view, as tracking_steps.h counts it) matched
// in the local window; found are the untracked points matched.
LocalMapSearch SearchLocalMapByProjection(const DefslamOptions& options,
                                          const OrbFeatures& features, const TrackingImage& image,
                                          DeformableMap* map, const Rigid3d& cam_from_world,
                                          const MatrixX3d& nodes, std::vector<char>* taken);

// At a keyframe: the matched points keep this observation's descriptor (the last
// `max_descriptors`) and take the most distinctive one as theirs.
void AddKeyframeDescriptors(const OrbFeatures& features, int max_descriptors, DeformableMap* map);

// New points for a keyframe: the features not taken, strongest first, at least `min_distance`
// pixels from `existing` and from each other, `border` pixels inside the image, up to `count`.
std::vector<int> NewPointFeatures(const OrbFeatures& features, const std::vector<char>& taken,
                                  const std::vector<Eigen::Vector2d>& existing,
                                  const Camera& camera, double min_distance, int border, int count);

}  // namespace sdslam
