#include "core/mesh.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

#include "core/random.h"

namespace sdslam {
namespace {

TEST(Mesh, GridHasExpectedTopologyAndNormals) {
  const TriangleMesh m =
      MakeGridMesh(5, 4, [](double u, double v) { return Eigen::Vector3d(u, v, 0); });
  EXPECT_EQ(m.num_vertices(), 20);
  EXPECT_EQ(m.num_faces(), 2 * 4 * 3);
  const MatrixX3d N = FaceNormals(m.V, m.F);
  for (int f = 0; f < m.num_faces(); ++f)
    EXPECT_NEAR(N(f, 2), -1.0, 1e-12);  // x right, y down: front faces -z
  const MatrixX3d VN = VertexNormals(m.V, m.F);
  for (int v = 0; v < m.num_vertices(); ++v) EXPECT_NEAR(VN(v, 2), -1.0, 1e-12);
}

TEST(Mesh, LocateOnGridReproducesTextureCoordinates) {
  const int nx = 7, ny = 5;
  // Any placement: the barycentric point of the located face interpolates the UVs exactly.
  const TriangleMesh m =
      MakeGridMesh(nx, ny, [](double u, double v) { return Eigen::Vector3d(u, v * v, u * v); });
  Rng rng(4);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d uv(rng.Uniform(), rng.Uniform());
    int face;
    Eigen::Vector3d b;
    LocateOnGrid(nx, ny, uv, &face, &b);
    ASSERT_GE(face, 0);
    ASSERT_LT(face, m.num_faces());
    EXPECT_NEAR(b.sum(), 1.0, 1e-12);
    EXPECT_GE(b.minCoeff(), -1e-12);
    Eigen::Vector2d back = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) back += b[k] * m.UV.row(m.F(face, k)).transpose();
    EXPECT_LT((back - uv).norm(), 1e-12);
  }
}

// A 101 x 101 grid clustered for about 700 vertices: 4 x 4 blocks (k = ceil(sqrt(10201 / 700))),
// 26 x 26 clusters, each at a vertex of its own block; joined right, down and along the
// triangulation's anti-diagonal (faces (a, c, b), (b, c, d)): 2 x 25 x 26 + 25 x 25 edges.
TEST(Mesh, ClusterWireframeOfAGridIsItsBlocks) {
  const int n = 101;
  const TriangleMesh m =
      MakeGridMesh(n, n, [](double u, double v) { return Eigen::Vector3d(u, v, 0.5); });
  const ClusteredWireframe w = ClusterWireframe(m, 700);
  ASSERT_EQ(w.vertices.size(), 26u * 26u);
  EXPECT_EQ(w.edges.size(), 2u * 25u * 26u + 25u * 25u);
  std::set<std::pair<int, int>> blocks;
  for (int v : w.vertices) blocks.insert({(v % n) / 4, (v / n) / 4});
  EXPECT_EQ(blocks.size(), w.vertices.size());  // one per block
  for (const auto& [a, b] : w.edges) {
    ASSERT_LT(a, static_cast<int>(w.vertices.size()));
    ASSERT_LT(b, static_cast<int>(w.vertices.size()));
    const int ia = w.vertices[a], ib = w.vertices[b];
    const int dx = (ib % n) / 4 - (ia % n) / 4, dy = (ib / n) / 4 - (ia / n) / 4;
    // Neighbouring blocks only, and never along the main diagonal.
    EXPECT_LE(std::abs(dx), 1);
    EXPECT_LE(std::abs(dy), 1);
    EXPECT_FALSE(dx == dy && dx != 0) << dx << " " << dy;
  }
  // Fewer clusters than asked for is never more than the mesh; an empty mesh gives nothing.
  EXPECT_EQ(ClusterWireframe(m, 1000000).vertices.size(), static_cast<size_t>(n * n));
  EXPECT_TRUE(ClusterWireframe(TriangleMesh(), 10).vertices.empty());
}

}  // namespace
}  // namespace sdslam
