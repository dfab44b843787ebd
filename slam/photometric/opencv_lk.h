// The baseline: cv::calcOpticalFlowPyrLK behind the tracker's interface. Patches are tracked
// from the reference image into the current one, seeded at uv_init; SSIM as for the other
// models (LS gain/bias correction), so the comparison isolates the tracking itself.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "slam/photometric/lk_tracker.h"

namespace sdslam {

// An OpenCV pyramid (cv::buildOpticalFlowPyramid) of an 8-bit grey image.
std::vector<cv::Mat> BuildOpenCvPyramid(const cv::Mat& gray8, const LkOptions& lk);

void TrackWithOpenCv(const std::vector<cv::Mat>& ref_pyramid,
                     const std::vector<cv::Mat>& cur_pyramid,
                     const std::vector<ReferencePatch>& patches,
                     const std::vector<Eigen::Vector2d>& uv_init, const cv::Mat& cur_level0,
                     const TrackerOptions& options, std::vector<TrackResult>* results);

}  // namespace sdslam
