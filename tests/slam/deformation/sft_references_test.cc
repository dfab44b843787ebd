// The SfT bench's references on surfaces whose answer is known: a bent sheet the template can
// represent exactly has a floor of zero; a known camera is recovered on fixed nodes; a rigid
// motion of the surface is its own gauge.
#include "slam/deformation/sft_references.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/mesh.h"
#include "core/random.h"

namespace sdslam {
namespace {

struct Sheet {
  Template tmpl;
  std::vector<EmbeddedPoint> points;
  std::vector<int> all;
  Sheet() {
    // 6 x 6 nodes over 0.5 x 0.5 m at depth 1, 200 points at random faces and coordinates.
    const TriangleMesh m = MakeGridMesh(6, 6, [](double u, double v) {
      return Eigen::Vector3d(-0.25 + 0.5 * u, -0.25 + 0.5 * v, 1.0);
    });
    tmpl = BuildTemplate(m.V, m.F, LaplacianWeights::kMeanValue);
    Rng rng(4);
    for (int i = 0; i < 200; ++i) {
      EmbeddedPoint e;
      e.face = static_cast<int>(rng.Uniform(0, m.F.rows() - 1e-9));
      const double a = rng.Uniform(), b = rng.Uniform() * (1 - a);
      e.bary = Eigen::Vector3d(a, b, 1 - a - b);
      points.push_back(e);
      all.push_back(i);
    }
  }
  // Every node moved by a smooth bend; the points where the bent mesh puts them.
  MatrixX3d Bent() const {
    MatrixX3d X = tmpl.V_rest;
    for (int v = 0; v < X.rows(); ++v) X(v, 2) += 0.2 * X(v, 0) * X(v, 0) - 0.1 * X(v, 1);
    return X;
  }
  std::vector<Eigen::Vector3d> On(const MatrixX3d& X) const {
    std::vector<Eigen::Vector3d> p;
    for (const EmbeddedPoint& e : points) p.push_back(PointOnMesh(tmpl.F, X, e));
    return p;
  }
};

TEST(SftReferences, TheFloorOfARepresentableSurfaceIsZero) {
  const Sheet s;
  const MatrixX3d X = s.Bent();
  const TemplateFloor f = FitTemplateToPoints(s.tmpl, s.points, s.all, s.On(X), 1e-9);
  ASSERT_TRUE(f.ok);
  EXPECT_LT(f.rms_m, 1e-9);
  EXPECT_LT((f.X - X).cwiseAbs().maxCoeff(), 1e-6);
  // A surface between the nodes' reach (a bump inside one face) cannot be represented.
  std::vector<Eigen::Vector3d> bumped = s.On(X);
  bumped[7].z() += 0.01;
  EXPECT_GT(FitTemplateToPoints(s.tmpl, s.points, s.all, bumped, 1e-9).rms_m, 1e-4);
  EXPECT_FALSE(FitTemplateToPoints(s.tmpl, s.points, {0, 1}, {bumped[0], bumped[1]}).ok);
}

TEST(SftReferences, TheCameraOnFixedNodesIsRecovered) {
  const Sheet s;
  const MatrixX3d X = s.Bent();
  const Camera cam = MakeDefaultCamera(640, 480, 30);
  const Rigid3d truth(
      Eigen::Matrix3d(Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 2, 0).normalized())),
      Eigen::Vector3d(0.03, -0.02, 0.1));
  std::vector<SftObservation> obs;
  const std::vector<Eigen::Vector3d> p = s.On(X);
  for (size_t i = 0; i < p.size(); ++i)
    obs.push_back({static_cast<int>(i), cam.Project(truth * p[i])});
  Rigid3d pose;  // from the identity
  ASSERT_TRUE(SolvePoseOnFixedNodes(s.tmpl, s.points, obs, X, cam, &pose));
  EXPECT_LT((pose.translation - truth.translation).norm(), 1e-6);
  EXPECT_LT(pose.rotation.angularDistance(truth.rotation), 1e-6);
}

TEST(SftReferences, ARigidMotionOfTheSurfaceIsItsGauge) {
  const Sheet s;
  Sim3 g;
  ASSERT_TRUE(GaugeMotion(s.tmpl, s.points, s.all, s.On(s.tmpl.V_rest), &g));
  EXPECT_LT(g.t.norm(), 1e-9);
  const Eigen::Matrix3d R(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d t(0.1, 0, -0.05);
  std::vector<Eigen::Vector3d> moved;
  for (const Eigen::Vector3d& q : s.On(s.tmpl.V_rest)) moved.push_back(R * q + t);
  ASSERT_TRUE(GaugeMotion(s.tmpl, s.points, s.all, moved, &g));
  for (const Eigen::Vector3d& q : s.On(s.tmpl.V_rest))
    EXPECT_LT((g * (R * q + t) - q).norm(), 1e-9) << "the gauge undoes the motion";
  EXPECT_FALSE(GaugeMotion(s.tmpl, s.points, {0, 1}, {moved[0], moved[1]}, &g));
}

}  // namespace
}  // namespace sdslam
