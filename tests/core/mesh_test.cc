#include "core/mesh.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace sdslam
