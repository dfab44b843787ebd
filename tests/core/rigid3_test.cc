#include "core/rigid3.h"

#include <gtest/gtest.h>

#include "core/random.h"

namespace sdslam {
namespace {

Rigid3d RandomPose(Rng* rng) {
  Eigen::Quaterniond q(rng->Gaussian(), rng->Gaussian(), rng->Gaussian(), rng->Gaussian());
  return Rigid3d(q.normalized(),
                 Eigen::Vector3d(rng->Gaussian(), rng->Gaussian(), rng->Gaussian()));
}

TEST(Rigid3d, ComposesRightToLeftAndInverts) {
  Rng rng(3);
  for (int i = 0; i < 50; ++i) {
    const Rigid3d a_from_b = RandomPose(&rng), b_from_c = RandomPose(&rng);
    const Eigen::Vector3d p_c(rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
    EXPECT_LT(((a_from_b * b_from_c) * p_c - a_from_b * (b_from_c * p_c)).norm(), 1e-12);
    EXPECT_LT((a_from_b.Inverse() * (a_from_b * p_c) - p_c).norm(), 1e-12);
    EXPECT_LT(
        (a_from_b.ToMatrix() * a_from_b.Inverse().ToMatrix() - Eigen::Matrix4d::Identity()).norm(),
        1e-12);
  }
}

TEST(Rigid3d, LookAtPointsTheOpticalAxisAtTheTarget) {
  const Eigen::Vector3d eye(0.1, -0.2, -0.8), target(0.0, 0.05, 0.0);
  const Rigid3d world_from_cam = LookAt(eye, target, Eigen::Vector3d::UnitY());
  const Eigen::Vector3d t_in_cam = world_from_cam.Inverse() * target;
  EXPECT_NEAR(t_in_cam.x(), 0, 1e-12);
  EXPECT_NEAR(t_in_cam.y(), 0, 1e-12);
  EXPECT_NEAR(t_in_cam.z(), (target - eye).norm(), 1e-12);
  // Image y points down the world's y as far as possible.
  EXPECT_GT((world_from_cam.R() * Eigen::Vector3d::UnitY()).y(), 0.9);
  EXPECT_NEAR(world_from_cam.R().determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace sdslam
