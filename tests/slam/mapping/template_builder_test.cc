// Template building and scale alignment on closed-form cases.
#include <gtest/gtest.h>

#include <cmath>

#include "core/random.h"
#include "slam/deformation/template.h"
#include "slam/mapping/shape_from_normals.h"
#include "slam/mapping/template_builder.h"

namespace sdslam {
namespace {

// A tilted plane z = 1 + 0.3 x - 0.2 y seen by a camera at the origin: the point at x.
Eigen::Vector3d PlanePoint(const Eigen::Vector2d& x) {
  const double z = 1.0 / (1 - 0.3 * x.x() + 0.2 * x.y());
  return z * Eigen::Vector3d(x.x(), x.y(), 1);
}

std::vector<Eigen::Vector2d> RandomPoints(int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector2d> x;
  for (int i = 0; i < n; ++i) x.emplace_back(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.2, 0.2));
  return x;
}

TEST(TemplateBuilder, GridAndDelaunayLieOnTheSurfaceAndEmbedEveryPoint) {
  const auto x = RandomPoints(150, 3);
  for (TemplateKind kind : {TemplateKind::kGrid, TemplateKind::kDelaunay}) {
    TemplateBuildOptions o;
    o.kind = kind;
    TriangleMesh m;
    std::string why;
    ASSERT_TRUE(BuildSurfaceTemplate(x, PlanePoint, o, &m, &why)) << why;
    EXPECT_EQ(m.num_vertices(), kind == TemplateKind::kGrid ? 100 : 150);
    for (int v = 0; v < m.num_vertices(); ++v) {
      const Eigen::Vector3d p = m.V.row(v);
      EXPECT_NEAR(p.z(), 1 + 0.3 * p.x() - 0.2 * p.y(), 1e-12);
    }
    // Every point embeds by its ray, at the plane's depth, into a face winding like the grid's.
    int embedded = 0;
    for (const auto& xi : x) {
      EmbeddedPoint e;
      double z;
      if (!EmbedByRay(m.F, m.V, xi, &e, &z)) continue;
      ++embedded;
      EXPECT_NEAR(z, PlanePoint(xi).z(), 1e-9);
      EXPECT_NEAR((PointOnMesh(m.F, m.V, e) - PlanePoint(xi)).norm(), 0, 1e-9);
    }
    // The Delaunay mesh drops long border triangles, so a few hull points may be missed.
    EXPECT_GE(embedded, kind == TemplateKind::kGrid ? 150 : 140);
    const MatrixX3d N = FaceNormals(m.V, m.F);
    for (int f = 0; f < N.rows(); ++f)
      EXPECT_LT(N(f, 2), 0) << "faces wind toward the camera like the grid";
  }
  TriangleMesh m;
  std::string why;
  EXPECT_FALSE(BuildSurfaceTemplate({{0, 0}, {0.1, 0.1}, {0.2, 0.2}}, PlanePoint,
                                    TemplateBuildOptions(), &m, &why));
}

TEST(TemplateBuilder, ScaleAlignmentIsExactAndRobust) {
  const auto x = RandomPoints(100, 4);
  std::vector<Eigen::Vector3d> surf, map;
  Rng rng(9);
  for (size_t i = 0; i < x.size(); ++i) {
    surf.push_back(PlanePoint(x[i]));
    Eigen::Vector3d m = 0.37 * surf.back();
    if (i % 5 == 0)
      m += Eigen::Vector3d(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), rng.Uniform(0.05, 0.2));
    map.push_back(m);
  }
  AlignmentOptions o;
  const AlignmentResult r = AlignSurfaceToMap(surf, map, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.map_from_surface.scale, 0.37, 1e-9);
  EXPECT_EQ(r.inliers, 80);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_EQ(r.inlier[i], i % 5 != 0);
  o.similarity = true;
  const AlignmentResult s = AlignSurfaceToMap(surf, map, o);
  ASSERT_TRUE(s.ok);
  EXPECT_NEAR(s.map_from_surface.scale, 0.37, 1e-9);
  EXPECT_LT(s.rms, 1e-9);
  // Too few points, or most of them disagreeing: a failure with a reason.
  EXPECT_FALSE(AlignSurfaceToMap({surf[0], surf[1]}, {map[0], map[1]}, AlignmentOptions()).ok);
  std::vector<Eigen::Vector3d> noise;
  for (size_t i = 0; i < x.size(); ++i)
    noise.push_back(Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(0.2, 3)));
  const AlignmentResult bad = AlignSurfaceToMap(surf, noise, AlignmentOptions());
  EXPECT_FALSE(bad.ok && bad.rms < 0.01);
}

TEST(ShapeFromNormals, FitToDepthsReproducesASmoothSurface) {
  const auto x = RandomPoints(200, 6);
  std::vector<double> z;
  for (const auto& xi : x) z.push_back(0.8 * PlanePoint(xi).z());
  DepthSurface d;
  ShapeFromNormalsOptions o;
  o.smoothness = 1e-6;
  ASSERT_TRUE(d.FitToDepths(x, z, o).ok);
  for (size_t i = 0; i < x.size(); i += 7) EXPECT_NEAR(d.Depth(x[i]) / z[i], 1.0, 2e-3);
  EXPECT_FALSE(d.FitToDepths({{0, 0}}, {1.0}, o).ok);
  EXPECT_FALSE(d.FitToDepths(x, std::vector<double>(x.size(), -1.0), o).ok);
}

}  // namespace
}  // namespace sdslam
