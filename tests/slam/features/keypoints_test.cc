// Keypoints for a keyframe: masked, away from the border, from existing points and each other.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "slam/features/keypoints.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

// Blurred noise: corners everywhere.
cv::Mat Blobs() { return testing::BlurredNoise(320, 240, 5, 1.5); }

TEST(Keypoints, MaskedBorderedAndSpread) {
  const cv::Mat img = Blobs();
  cv::Mat mask = cv::Mat::zeros(img.size(), CV_8UC1);
  mask(cv::Rect(0, 0, 160, 240)).setTo(255);  // the left half is a tool
  const std::vector<Eigen::Vector2d> existing = {{240, 120}, {200, 60}};
  KeypointOptions o;
  o.max_points = 80;
  const auto pts = DetectKeypoints(img, mask, existing, o);
  ASSERT_GT(pts.size(), 30u);
  EXPECT_LE(pts.size(), 80u);
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto& p = pts[i];
    EXPECT_GE(p.x(), 160 + o.mask_margin) << "inside the dilated mask";
    EXPECT_GE(p.y(), o.border);
    EXPECT_LE(p.x(), 319 - o.border);
    EXPECT_LE(p.y(), 239 - o.border);
    for (const auto& e : existing) EXPECT_GE((p - e).norm(), o.min_distance);
    for (size_t j = 0; j < i; ++j) EXPECT_GE((p - pts[j]).norm(), o.min_distance);
  }
  // Without a mask both halves get corners.
  const auto all = DetectKeypoints(img, cv::Mat(), {}, o);
  int left = 0;
  for (const auto& p : all) left += p.x() < 160;
  EXPECT_GT(left, 15);
  // A flat image has none.
  EXPECT_TRUE(DetectKeypoints(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), cv::Mat(), {}, o).empty());
}

}  // namespace
}  // namespace sdslam
