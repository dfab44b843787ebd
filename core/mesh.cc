#include "core/mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>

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

// Vertex clustering (Rossignac and Borrel 1993).
ClusteredWireframe ClusterWireframe(const TriangleMesh& rest, int target) {
  ClusteredWireframe out;
  std::vector<int>* reps = &out.vertices;
  std::vector<std::pair<int, int>>* edges = &out.edges;
  const int nv = rest.num_vertices();
  if (nv == 0 || rest.num_faces() == 0 || target < 1) return out;
  std::vector<double> lengths;
  for (int f = 0; f < rest.num_faces(); ++f)
    for (int e = 0; e < 3; ++e)
      lengths.push_back((rest.V.row(rest.F(f, e)) - rest.V.row(rest.F(f, (e + 1) % 3))).norm());
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  const double edge = std::max(lengths[lengths.size() / 2], 1e-9);
  const double k = std::max(1.0, std::ceil(std::sqrt(static_cast<double>(nv) / target)));
  const double h = k * edge * 0.999;  // cells hold k x k vertices of a regular grid
  const Eigen::RowVector3d lo = rest.V.colwise().minCoeff();
  std::map<std::array<long, 3>, int> cell_of;
  std::vector<int> cluster(nv);
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  for (int v = 0; v < nv; ++v) {
    std::array<long, 3> c;
    for (int a = 0; a < 3; ++a) c[a] = static_cast<long>(std::floor((rest.V(v, a) - lo[a]) / h));
    auto [it, added] = cell_of.emplace(c, static_cast<int>(sum.size()));
    if (added) {
      sum.emplace_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    cluster[v] = it->second;
    sum[it->second] += rest.V.row(v).transpose();
    ++count[it->second];
  }
  std::vector<double> best(sum.size(), std::numeric_limits<double>::infinity());
  reps->assign(sum.size(), -1);
  for (int v = 0; v < nv; ++v) {
    const int c = cluster[v];
    const double d = (rest.V.row(v).transpose() - sum[c] / count[c]).squaredNorm();
    if (d < best[c]) {
      best[c] = d;
      (*reps)[c] = v;
    }
  }
  std::set<std::pair<int, int>> seen;
  for (int f = 0; f < rest.num_faces(); ++f)
    for (int e = 0; e < 3; ++e) {
      int a = cluster[rest.F(f, e)], b = cluster[rest.F(f, (e + 1) % 3)];
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      if (seen.insert({a, b}).second) edges->push_back({a, b});
    }
  return out;
}

}  // namespace sdslam
