// The template's precomputation and its ray casts, on a plane whose answers are closed-form.
#include "slam/deformation/template.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/mesh.h"

namespace sdslam {
namespace {

// 5 x 5 nodes over [0, 0.4]^2 at depth `z` (camera frame), 32 faces.
TriangleMesh Plane(double z) {
  return MakeGridMesh(5, 5,
                      [z](double u, double v) { return Eigen::Vector3d(0.4 * u, 0.4 * v, z); });
}

TEST(Template, RestEdgesAndThePlaneHasNoLaplacian) {
  const TriangleMesh m = Plane(1);
  const Template t = BuildTemplate(m.V, m.F, LaplacianWeights::kCotangent);
  EXPECT_EQ(t.num_nodes(), 25);
  // Unique edges of a 4 x 4-cell grid with one diagonal per cell: 2 * 4 * 5 + 16.
  EXPECT_EQ(t.edges.size(), 56u);
  for (const auto& e : t.edges) EXPECT_LT(e[0], e[1]);
  EXPECT_EQ(t.rings.size(), 9u) << "the 3 x 3 interior nodes";
  for (const auto& ring : t.rings) EXPECT_LT(RingLaplacian(ring, t.V_rest).norm(), 1e-12);
  const std::vector<int> zone0 = GrowZone(t, {0}, 0);
  EXPECT_EQ(zone0.size(), 3u);
  const std::vector<int> zone1 = GrowZone(t, {0}, 1);
  EXPECT_GT(zone1.size(), zone0.size());
  for (int v : zone0) EXPECT_NE(std::find(zone1.begin(), zone1.end(), v), zone1.end());
  // Rings past the mesh's extent end at the whole mesh (a million rings ran a million passes
  // over it: `--set system.join.support_rings=1000000` hung the run).
  EXPECT_EQ(GrowZone(t, {0}, 1000000).size(), 25u);
  EXPECT_EQ(GrowZone(t, {0}, 8), GrowZone(t, {0}, 1000000));
}

TEST(Template, RaysHitTheRightFaceAtTheRightDepth) {
  const TriangleMesh m = Plane(2);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.13, 0.27), Eigen::Vector2d(0.31, 0.05)}) {
    // The point (p, 2) seen along the ray x = p / 2.
    EmbeddedPoint e;
    double depth = 0;
    ASSERT_TRUE(EmbedByRay(m.F, m.V, p / 2, &e, &depth));
    EXPECT_NEAR(depth, 2, 1e-12);
    EXPECT_TRUE(PointOnMesh(m.F, m.V, e).isApprox(Eigen::Vector3d(p.x(), p.y(), 2), 1e-12));
    EXPECT_GE(e.bary.minCoeff(), -1e-12);
    EXPECT_NEAR(e.bary.sum(), 1, 1e-12);
  }
  EmbeddedPoint e;
  EXPECT_FALSE(EmbedByRay(m.F, m.V, Eigen::Vector2d(0.5, 0.5), &e)) << "beyond the mesh";
  const MatrixX3d behind = -m.V;
  EXPECT_FALSE(EmbedByRay(m.F, behind, Eigen::Vector2d(-0.05, -0.05), &e)) << "behind the camera";
  Eigen::Vector3d bary;
  double s;
  EXPECT_FALSE(RayPlaneHit({0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 0, 0}, &bary, &s)) << "parallel";
}

}  // namespace
}  // namespace sdslam
