#include "slam/deformation/sft_optimizer.h"

#include <gtest/gtest.h>

#include "core/random.h"

namespace sdslam {
namespace {

// A flat 0.6 m template at z = 0, seen from z = -0.7 by a camera that moves; exact observations
// of 150 embedded points: the pose comes back exactly and the surface stays flat.
TEST(SftOptimizer, RecoversAMovedCameraOnARigidTemplate) {
  const TriangleMesh m = MakeGridMesh(10, 10, [](double u, double v) { return Eigen::Vector3d(0.6 * u - 0.3, 0.6 * v - 0.3, 0); });
  const Template t = BuildTemplate(m.V, m.F, LaplacianWeights::kMeanValue);
  const Camera cam = MakeDefaultCamera(640, 480, 30);
  Rng rng(7);
  std::vector<EmbeddedPoint> pts;
  for (int i = 0; i < 150; ++i) {
    EmbeddedPoint p;
    LocateOnGrid(10, 10, {rng.Uniform(0.05, 0.95), rng.Uniform(0.05, 0.95)}, &p.face, &p.bary);
    pts.push_back(p);
  }
  const Rigid3d prev = LookAt({0, 0, -0.7}, {0, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();
  const Rigid3d truth = LookAt({0.03, -0.02, -0.68}, {0.01, 0, 0}, Eigen::Vector3d(0.05, 1, 0)).Inverse();
  std::vector<SftObservation> obs;
  for (size_t i = 0; i < pts.size(); ++i) obs.push_back({static_cast<int>(i), cam.Project(truth * PointOnMesh(t.F, t.V_rest, pts[i]))});
  // 10 gross outliers.
  for (int i = 0; i < 10; ++i) obs[i * 7].uv += Eigen::Vector2d(rng.Uniform(20, 40), rng.Uniform(-40, -20));
  Rigid3d T = prev;
  MatrixX3d X = t.V_rest;
  SftOptions o;
  o.camera_prior.setConstant(1e-6);  // the camera really moved: almost no prior
  std::vector<bool> inlier;
  const SftSummary s = OptimizeFrame(t, pts, obs, cam, prev, o, &T, &X, &inlier);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_LT((T.translation - truth.translation).norm(), 1e-4);
  EXPECT_LT(T.rotation.angularDistance(truth.rotation), 1e-4);
  EXPECT_LT((X - t.V_rest).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(s.inliers, 140);
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(inlier[i * 7]);
  EXPECT_LT(s.rms_reprojection_px, 0.05);
  EXPECT_GT(s.iterations, 0);
}

TEST(SftOptimizer, TooFewObservationsIsAnExpectedFailure) {
  const TriangleMesh m = MakeGridMesh(4, 4, [](double u, double v) { return Eigen::Vector3d(u, v, 0); });
  const Template t = BuildTemplate(m.V, m.F, LaplacianWeights::kMeanValue);
  Rigid3d T = LookAt({0.5, 0.5, -1}, {0.5, 0.5, 0}, Eigen::Vector3d::UnitY()).Inverse();
  MatrixX3d X = t.V_rest;
  const SftSummary s = OptimizeFrame(t, {}, {}, MakeDefaultCamera(640, 480, 30), T, SftOptions(), &T, &X);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("too few observations"), std::string::npos);
}

}  // namespace
}  // namespace sdslam
