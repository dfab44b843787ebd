#include "core/camera.h"

#include <gtest/gtest.h>

#include "core/random.h"

namespace sdslam {
namespace {

TEST(Camera, ProjectUnprojectRoundTrip) {
  Camera c = MakeDefaultCamera(640, 480, 30);
  Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.2, 0.2), rng.Uniform(0.2, 2.0));
    const Eigen::Vector2d uv = c.Project(p);
    EXPECT_LT((c.Unproject(uv, p.z()) - p).norm(), 1e-12);
  }
}

TEST(Camera, PrincipalPointIsTheCentreOfThePixelGrid) {
  const Camera c = MakeDefaultCamera(640, 480, 30);
  // Pixel (0,0) is the centre of the top-left pixel: the optical axis hits (319.5, 239.5).
  const Eigen::Vector2d uv = c.Project({0, 0, 1});
  EXPECT_DOUBLE_EQ(uv.x(), 319.5);
  EXPECT_DOUBLE_EQ(uv.y(), 239.5);
  EXPECT_DOUBLE_EQ(c.fx, 512.0);
}

TEST(Camera, DistortionInverseConverges) {
  Camera c = MakeDefaultCamera(640, 480, 30);
  c.k1 = -0.2;
  c.k2 = 0.05;
  c.p1 = 0.001;
  c.p2 = -0.0005;
  Rng rng(2);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p(rng.Uniform(-0.4, 0.4), rng.Uniform(-0.3, 0.3), 1.0);
    const Eigen::Vector2d uv = c.Project(p);
    EXPECT_LT((c.PixelToNormalized(uv) - p.head<2>()).norm(), 1e-9);
  }
}

TEST(Camera, CheckRejectsBadIntrinsics) {
  Camera c = MakeDefaultCamera(640, 480, 30);
  std::string why;
  EXPECT_TRUE(c.Check(&why));
  c.fx = 0;
  EXPECT_FALSE(c.Check(&why));
  EXPECT_NE(why.find("focal"), std::string::npos);
  c = MakeDefaultCamera(640, 480, 30);
  c.width = 0;
  EXPECT_FALSE(c.Check(&why));
  EXPECT_NE(why.find("image size"), std::string::npos);
}

}  // namespace
}  // namespace sdslam
