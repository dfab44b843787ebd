// The procedural images: pure functions of their seed, with the statistics their scenes rely on
// (the mandala is high-texture and colourful, the tissue low-texture and reddish).
#include "sim/procedural.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace sdslam {
namespace {

double GradientEnergy(const cv::Mat& bgr) {
  cv::Mat g, gx, gy;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  g.convertTo(g, CV_32F);
  cv::Sobel(g, gx, CV_32F, 1, 0);
  cv::Sobel(g, gy, CV_32F, 0, 1);
  return cv::mean(gx.mul(gx) + gy.mul(gy))[0];
}

TEST(Procedural, ValueNoiseIsSmoothBoundedAndSeeded) {
  const ValueNoise a(1), b(1), c(2);
  double lo = 1e9, hi = -1e9, max_step = 0;
  for (int i = 0; i < 2000; ++i) {
    const double x = 0.013 * i, y = 0.007 * i;
    const double v = a.Fbm(x, y, 4);
    EXPECT_EQ(v, b.Fbm(x, y, 4)) << "same seed, same noise";
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    max_step = std::max(max_step, std::abs(a.Sample(x + 1e-3, y) - a.Sample(x, y)));
  }
  EXPECT_GE(lo, -1.5);
  EXPECT_LE(hi, 1.5);
  EXPECT_GT(hi - lo, 0.5) << "it varies";
  EXPECT_LT(max_step, 0.02) << "continuous: a 1e-3 step moves one octave little";
  EXPECT_NE(a.Fbm(3.3, 4.4, 4), c.Fbm(3.3, 4.4, 4)) << "another seed, other noise";
}

TEST(Procedural, TexturesAreSeededAndHaveTheirScenesTexture) {
  const cv::Mat m1 = MakeMandalaTexture(1, 256), m1b = MakeMandalaTexture(1, 256),
                m2 = MakeMandalaTexture(2, 256);
  ASSERT_EQ(m1.size(), cv::Size(256, 256));
  ASSERT_EQ(m1.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(m1, m1b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(m1, m2, cv::NORM_L1), 0);
  const cv::Mat t = MakeTissueTexture(1, 256);
  ASSERT_EQ(t.type(), CV_8UC3);
  const cv::Scalar mean = cv::mean(t);
  EXPECT_GT(mean[2], mean[1]) << "tissue is reddish (red over green)";
  EXPECT_GT(mean[2], mean[0]) << "and red over blue";
  EXPECT_GT(GradientEnergy(m1), 3 * GradientEnergy(t)) << "the mandala is the high-texture one";
  const cv::Mat lens = MakeCoveredLensImage(1, 320, 240);
  ASSERT_EQ(lens.size(), cv::Size(320, 240));
  EXPECT_LT(cv::mean(lens)[2], 128) << "a covered lens is dark";
  EXPECT_LT(GradientEnergy(lens), GradientEnergy(t)) << "and defocused";
}

}  // namespace
}  // namespace sdslam
