// The two data-association steps of a tracked frame (paper section III-A, Fig. 2), as free
// functions over the map: step 1 tracks the map points' patches from the previous frame,
// step 2 re-finds the template's untracked points in view from their reference keyframes.
// The deformable optimisation between them is slam/deformation/sft_optimizer.h.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/image.h"
#include "core/rigid3.h"
#include "slam/system/deformable_map.h"
#include "slam/system/options.h"

namespace sdslam {

// One frame as the steps see it.
struct TrackingImage {
  const Camera& camera;
  const ImagePyramid& pyramid;  // grey, float, no gradients
  const cv::Mat& mask;          // CV_8UC1, 255 on masked (tool) pixels, already dilated; or empty
  bool Masked(const Eigen::Vector2d& uv) const;
};

// Step 1: every tracked point from its last position, by the frame-to-frame tracker; embedded
// points with their patch warped by the homography their face moved by (eq. 3) from the last
// estimate `cam_from_world` and the map's current nodes, when `options.homography`. Points
// whose track fails or ends on a masked pixel stop being tracked. Returns the points tracked.
// With `options.flow_prior` and both OpenCV pyramids (8-bit, cv::buildOpticalFlowPyramid) given,
// the previous image's flow seeds each point (FrameToFrameOptions::flow_prior).
int TrackFrameToFrame(const FrameToFrameOptions& options, const TrackingImage& image,
                      const Rigid3d& cam_from_world, DeformableMap* map,
                      const std::vector<cv::Mat>& previous_pyramid8 = {},
                      const std::vector<cv::Mat>& pyramid8 = {});

struct LocalMapSearch {
  int in_view = 0;  // the local map: template points in the image, facing the camera as in
                    // their reference keyframe
  std::vector<std::pair<PointId, Eigen::Vector2d>> found;  // re-found untracked points, pixels
  std::vector<char> in_local_map;  // per embedding slot: 1 when the point is in the local map
};

// Where the template point `p` projects with (cam_from_world, nodes): false unless in front of
// the camera, `margin` pixels inside the image and facing the camera as in its reference
// keyframe (the local map). `tri`: its face in the camera frame.
bool ProjectLocalMapPoint(const Camera& camera, const MatrixX3i& faces, const MapPoint& p,
                          const Rigid3d& cam_from_world, const MatrixX3d& nodes, int margin,
                          Eigen::Vector2d* uv, Eigen::Vector3d tri[3]);

// Step 2's search: the template's points projected with (cam_from_world, nodes); the untracked
// ones in view re-found by the local-map tracker from their reference patches. When step 1
// failed (`step1_ok` false), a re-found point must also pass the frame-to-frame SSIM threshold
// `rescue_ssim` (none: no such test).
LocalMapSearch SearchLocalMap(const LocalMapOptions& options, const TrackingImage& image,
                              const DeformableMap& map, const Rigid3d& cam_from_world,
                              const MatrixX3d& nodes, bool step1_ok,
                              std::optional<double> rescue_ssim);

// The normalised cross-correlation of two images of one size (1 for two flat images, 0 for a
// flat and a textured one; 1 when the sizes differ or one is missing: no evidence of a change).
double FrameCorrelation(const cv::Mat& a, const cv::Mat& b);
// The pyramid's first level at most ~100 pixels wide, copied: the abrupt-change test's image.
cv::Mat CoarseLevel(const ImagePyramid& pyramid);

}  // namespace sdslam
