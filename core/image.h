// Grey float images and pyramids for the photometric trackers.
// Level l has pixel (0,0) at the centre of the top-left pixel and coordinates x_l = x_0 / 2^l
// (cv::pyrDown keeps pixel 2i of level l as pixel i of level l+1).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/status.h"

namespace sdslam {

// BGR / grey, 8-bit or float -> CV_32FC1 grey in grey levels (0..255 for 8-bit input).
cv::Mat ToGrayFloat(const cv::Mat& image);

struct ImagePyramid {
  std::vector<cv::Mat> levels;          // CV_32FC1, level 0 full resolution
  std::vector<cv::Mat> grad_x, grad_y;  // Scharr / 32: grey levels per pixel; empty unless asked
  int num_levels() const { return static_cast<int>(levels.size()); }
};

// Builds `num_levels` levels (>= 1), stopping early when a level would be smaller than
// `min_size` pixels on a side. With gradients, also the Scharr derivatives of every level.
ImagePyramid BuildPyramid(const cv::Mat& image, int num_levels, bool with_gradients,
                          int min_size = 8);

// Bilinear sample of a CV_32FC1 image; coordinates are clamped to the image.
inline float SampleBilinear(const cv::Mat& img, double x, double y) {
  const double xc = std::min(std::max(x, 0.0), img.cols - 1.000001);
  const double yc = std::min(std::max(y, 0.0), img.rows - 1.000001);
  const int x0 = static_cast<int>(xc), y0 = static_cast<int>(yc);
  const float a = static_cast<float>(xc - x0), b = static_cast<float>(yc - y0);
  const float* r0 = img.ptr<float>(y0) + x0;
  const float* r1 = img.ptr<float>(y0 + 1) + x0;
  return (1 - b) * ((1 - a) * r0[0] + a * r0[1]) + b * ((1 - a) * r1[0] + a * r1[1]);
}

}  // namespace sdslam
