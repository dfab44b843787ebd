#include "core/mesh.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace sdslam {

MatrixX3d FaceNormals(const MatrixX3d& V, const MatrixX3i& F) {
  MatrixX3d N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    N.row(f) = (len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero()).transpose();
  }
  return N;
}

MatrixX3d VertexNormals(const MatrixX3d& V, const MatrixX3i& F) {
  MatrixX3d N = MatrixX3d::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);  // length = 2 x area
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double len = N.row(v).norm();
    if (len > 0) N.row(v) /= len;
  }
  return N;
}

void LocateOnGrid(int nx, int ny, const Eigen::Vector2d& uv, int* face, Eigen::Vector3d* bary) {
  const double x = std::clamp(uv.x(), 0.0, 1.0) * (nx - 1);
  const double y = std::clamp(uv.y(), 0.0, 1.0) * (ny - 1);
  const int i = std::min(static_cast<int>(std::floor(x)), nx - 2);
  const int j = std::min(static_cast<int>(std::floor(y)), ny - 2);
  const double s = x - i, t = y - j;  // local coordinates in the cell, [0,1]^2
  const int cell = j * (nx - 1) + i;
  // Cell vertices a=(0,0), b=(1,0), c=(0,1), d=(1,1); faces (a,c,b) and (b,c,d).
  if (s + t <= 1.0) {
    *face = 2 * cell;
    *bary = Eigen::Vector3d(1 - s - t, t, s);
  } else {
    *face = 2 * cell + 1;
    *bary = Eigen::Vector3d(1 - t, 1 - s, s + t - 1);
  }
}

}  // namespace sdslam
