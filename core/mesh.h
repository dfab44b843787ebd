// Triangle meshes in the libigl manner: V (#V x 3) vertex positions, F (#F x 3) vertex
// indices (counter-clockwise seen from the front side), UV (#V x 2) texture coordinates.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

namespace sdslam {

using MatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX2d = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

struct TriangleMesh {
  MatrixX3d V;
  MatrixX3i F;
  MatrixX2d UV;  // empty, or one row per vertex in [0,1]^2
  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
};

// A regular grid of nx x ny vertices over [0,1]^2 in UV; vertex (i, j) (column i, row j)
// has index j * nx + i and position `place(u, v)`; two triangles per cell.
// Faces wind counter-clockwise in (u, v) with v pointing down the image of the texture.
template <typename PlaceFn>
TriangleMesh MakeGridMesh(int nx, int ny, PlaceFn place) {
  TriangleMesh m;
  m.V.resize(nx * ny, 3);
  m.UV.resize(nx * ny, 2);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double u = static_cast<double>(i) / (nx - 1), v = static_cast<double>(j) / (ny - 1);
      m.UV.row(j * nx + i) << u, v;
      m.V.row(j * nx + i) = place(u, v).transpose();
    }
  }
  m.F.resize(2 * (nx - 1) * (ny - 1), 3);
  int f = 0;
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      m.F.row(f++) << a, c, b;
      m.F.row(f++) << b, c, d;
    }
  }
  return m;
}

// Unit face normals (#F x 3), right-handed from the winding.
MatrixX3d FaceNormals(const MatrixX3d& V, const MatrixX3i& F);
// Area-weighted unit vertex normals (#V x 3).
MatrixX3d VertexNormals(const MatrixX3d& V, const MatrixX3i& F);

// Locates the point with texture coordinate `uv` on a mesh made by MakeGridMesh(nx, ny):
// the face index and barycentric coordinates (of F's three vertices, summing to 1).
void LocateOnGrid(int nx, int ny, const Eigen::Vector2d& uv, int* face, Eigen::Vector3d* bary);

// A coarse wireframe of a mesh by vertex clustering (Rossignac and Borrel 1993): the vertices
// binned in cubes of k x the median edge length (k chosen for about `target` clusters), each
// cluster drawn at its vertex nearest the cluster's centroid (`vertices`, indices into the
// mesh), two clusters joined when a mesh edge joins them (`edges`, indices into `vertices`).
// On a regular grid, k x k blocks of vertices.
struct ClusteredWireframe {
  std::vector<int> vertices;
  std::vector<std::pair<int, int>> edges;
};
ClusteredWireframe ClusterWireframe(const TriangleMesh& mesh, int target);

}  // namespace sdslam
