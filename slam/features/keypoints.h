// Keypoints for a new keyframe (docs/mapping.md): FAST corners, masked (no
// tool pixels under the patch), kept away from the image border and from the points already
// tracked, spread over the image by a grid of buckets.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace sdslam {

struct KeypointOptions {
  int max_points = 150;      // new keypoints per keyframe at most
  int fast_threshold = 12;   // FAST intensity threshold; halved (down to 3) while too few are found
  int border = 16;           // pixels kept free at the image border (patch + pyramid margin)
  double min_distance = 12;  // pixels from any existing point and from each other
  int buckets = 8;           // buckets per side; each keeps its strongest corners
  int mask_margin = 8;       // pixels of dilation of the occluder mask
  bool Check(std::string* why) const;
};

// `gray8`: CV_8UC1. `mask`: empty or CV_8UC1 with 255 on pixels to avoid (tools).
// `existing`: pixels of the points already tracked. Strongest corners first.
std::vector<Eigen::Vector2d> DetectKeypoints(const cv::Mat& gray8, const cv::Mat& mask,
                                             const std::vector<Eigen::Vector2d>& existing,
                                             const KeypointOptions& options);

}  // namespace sdslam
