// Grey conversion, pyramids and bilinear sampling on images whose values are known in closed
// form (a linear ramp: every interpolation and every derivative is exact).
#include "core/image.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace sdslam {
namespace {

// I(x, y) = 3x + 2y + 10 on a w x h float image.
cv::Mat Ramp(int w, int h) {
  cv::Mat m(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<float>(y, x) = 3.0f * x + 2.0f * y + 10;
  return m;
}

TEST(Image, GreyConversionKeepsGreyLevels) {
  cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(0, 0, 255));  // pure red
  const cv::Mat g = ToGrayFloat(bgr);
  ASSERT_EQ(g.type(), CV_32FC1);
  EXPECT_NEAR(g.at<float>(0, 0), 0.299 * 255, 0.5);  // ITU-R 601 weights, as OpenCV's
  cv::Mat grey8(2, 2, CV_8UC1, cv::Scalar(77));
  EXPECT_FLOAT_EQ(ToGrayFloat(grey8).at<float>(1, 1), 77);
  cv::Mat bgra(2, 2, CV_8UC4, cv::Scalar(100, 100, 100, 0));
  EXPECT_NEAR(ToGrayFloat(bgra).at<float>(0, 1), 100, 0.5);
}

TEST(Image, PyramidHalvesAndStopsAtTheMinimumSize) {
  const ImagePyramid p = BuildPyramid(Ramp(100, 60), 8, false, 8);
  // 100x60, 50x30, 25x15, 13x8; the next (7x4) would be under 8 pixels.
  ASSERT_EQ(p.num_levels(), 4);
  EXPECT_EQ(p.levels[1].cols, 50);
  EXPECT_EQ(p.levels[3].rows, 8);
  EXPECT_TRUE(p.grad_x.empty());
  // Level l keeps pixel 2i of level l - 1: on a ramp, level 1's (x, y) is level 0's (2x, 2y).
  EXPECT_NEAR(p.levels[1].at<float>(10, 10), 3 * 20 + 2 * 20 + 10, 1e-3);
}

TEST(Image, GradientsOfARampAreItsSlopes) {
  const ImagePyramid p = BuildPyramid(Ramp(64, 48), 2, true);
  ASSERT_EQ(p.grad_x.size(), 2u);
  EXPECT_NEAR(p.grad_x[0].at<float>(20, 30), 3, 1e-4);
  EXPECT_NEAR(p.grad_y[0].at<float>(20, 30), 2, 1e-4);
  // One level up the slope per (coarser) pixel doubles.
  EXPECT_NEAR(p.grad_x[1].at<float>(10, 15), 6, 1e-3);
}

TEST(Image, BilinearSamplingIsExactOnARampAndClamps) {
  const cv::Mat r = Ramp(20, 10);
  EXPECT_NEAR(SampleBilinear(r, 3.25, 4.5), 3 * 3.25 + 2 * 4.5 + 10, 1e-4);
  EXPECT_NEAR(SampleBilinear(r, 0, 0), 10, 1e-5);
  EXPECT_NEAR(SampleBilinear(r, -5, 2), 3 * 0 + 2 * 2 + 10, 1e-4) << "clamped to the left edge";
  EXPECT_NEAR(SampleBilinear(r, 100, 100), 3 * 19 + 2 * 9 + 10, 1e-3) << "clamped to the corner";
}

}  // namespace
}  // namespace sdslam
