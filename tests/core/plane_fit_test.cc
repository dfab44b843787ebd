// FitPlane on points of known planes: the normal, the RMS off the plane, the angle between
// two planes; degenerate input (too few points, a line) fails.
#include "core/plane_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace sdslam {
namespace {

TEST(PlaneFit, NormalRmsAndAngleOfKnownPlanes) {
  std::vector<Eigen::Vector3d> flat, tilted, bumpy;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const Eigen::Vector3d p(0.1 * i, 0.1 * j, 1);
      flat.push_back(p);
      tilted.push_back(R * p);
      bumpy.push_back(p + Eigen::Vector3d(0, 0, (i + j) % 2 ? 0.01 : -0.01));
    }
  const PlaneFit a = FitPlane(flat), b = FitPlane(tilted), c = FitPlane(bumpy);
  ASSERT_TRUE(a.ok && b.ok && c.ok);
  EXPECT_NEAR(std::abs(a.normal.z()), 1, 1e-12);
  EXPECT_NEAR(a.rms, 0, 1e-12);
  EXPECT_NEAR(c.rms, 0.01, 1e-12);
  EXPECT_NEAR(AngleBetweenPlanes(a, b), 0.3 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(AngleBetweenPlanes(b, a), AngleBetweenPlanes(a, b), 1e-12);
  EXPECT_FALSE(FitPlane({flat[0], flat[1]}).ok);
  EXPECT_FALSE(
      FitPlane({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0)}).ok);
  EXPECT_EQ(AngleBetweenPlanes(a, FitPlane({})), 0);
}

}  // namespace
}  // namespace sdslam
