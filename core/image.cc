#include "core/image.h"

#include <opencv2/imgproc.hpp>

namespace sdslam {

cv::Mat ToGrayFloat(const cv::Mat& image) {
  SDSLAM_CHECK(!image.empty());
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = image;
  cv::Mat out;
  gray.convertTo(out, CV_32F);
  return out;
}

ImagePyramid BuildPyramid(const cv::Mat& image, int num_levels, bool with_gradients, int min_size) {
  SDSLAM_CHECK(num_levels >= 1);
  ImagePyramid p;
  p.levels.push_back(image.type() == CV_32FC1 ? image : ToGrayFloat(image));
  while (p.num_levels() < num_levels) {
    const cv::Mat& last = p.levels.back();
    if ((last.cols + 1) / 2 < min_size || (last.rows + 1) / 2 < min_size) break;
    cv::Mat down;
    cv::pyrDown(last, down);
    p.levels.push_back(down);
  }
  if (with_gradients) {
    for (const cv::Mat& l : p.levels) {
      cv::Mat gx, gy;
      cv::Scharr(l, gx, CV_32F, 1, 0, 1.0 / 32, 0, cv::BORDER_REPLICATE);
      cv::Scharr(l, gy, CV_32F, 0, 1, 1.0 / 32, 0, cv::BORDER_REPLICATE);
      p.grad_x.push_back(gx);
      p.grad_y.push_back(gy);
    }
  }
  return p;
}

}  // namespace sdslam
