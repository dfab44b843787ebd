#include "slam/system/rest_transfer.h"

#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "core/metrics/sim3.h"
#include "slam/deformation/template.h"

namespace sdslam {

RestTransfer TransferRest(const TriangleMesh& mesh, const Rigid3d& world_from_cam,
                          const MatrixX3i& old_F, const MatrixX3d& old_nodes_in_cam,
                          const MatrixX3d& old_rest, double max_depth_gap, int min_carried) {
  const int n = mesh.num_vertices();
  RestTransfer t;
  t.rest.resize(n, 3);
  for (int v = 0; v < n; ++v)
    t.rest.row(v) = (world_from_cam * Eigen::Vector3d(mesh.V.row(v))).transpose();
  if (old_F.rows() == 0 || old_nodes_in_cam.rows() != old_rest.rows()) return t;
  // The old rest shape at the surface point each vertex lies on.
  std::vector<int> carried;
  std::vector<Eigen::Vector3d> at_rest, now;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d p = mesh.V.row(v).transpose();
    if (!(p.z() > 0)) continue;
    EmbeddedPoint e;
    double z = 0;
    if (!EmbedByRay(old_F, old_nodes_in_cam, p.head<2>() / p.z(), &e, &z)) continue;
    if (!(std::abs(z - p.z()) <= max_depth_gap * p.z())) continue;
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) r += e.bary[k] * old_rest.row(old_F(e.face, k)).transpose();
    carried.push_back(v);
    at_rest.push_back(r);
    now.push_back(t.rest.row(v).transpose());
  }
  Sim3 align;
  if (static_cast<int>(carried.size()) < min_carried || !AlignUmeyama(now, at_rest, false, &align))
    return t;
  // The snapshot's edge vectors, turned as the carried part turned back to rest; the carried
  // vertices held (nearly) at their old rest positions:
  // min sum_edges |X_i - X_j - R (C_i - C_j)|^2 + w sum_carried |X_c - R_c|^2.
  std::set<std::pair<int, int>> edges;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  const double w = 1e4;
  std::vector<Eigen::Triplet<double>> A;
  MatrixX3d rhs = MatrixX3d::Zero(n, 3);
  for (const auto& [a, b] : edges) {
    const Eigen::RowVector3d d =
        (align.R * (t.rest.row(a) - t.rest.row(b)).transpose()).transpose();
    A.emplace_back(a, a, 1);
    A.emplace_back(b, b, 1);
    A.emplace_back(a, b, -1);
    A.emplace_back(b, a, -1);
    rhs.row(a) += d;
    rhs.row(b) -= d;
  }
  for (size_t k = 0; k < carried.size(); ++k) {
    A.emplace_back(carried[k], carried[k], w);
    rhs.row(carried[k]) += w * at_rest[k].transpose();
  }
  Eigen::SparseMatrix<double> M(n, n);
  M.setFromTriplets(A.begin(), A.end());
  // Vertices no edge reaches and no carried vertex holds would make M singular.
  // (they keep the snapshot's position, turned to rest).
  for (int v = 0; v < n; ++v) {
    if (M.coeff(v, v) != 0) continue;
    M.coeffRef(v, v) = 1;
    rhs.row(v) = (align * Eigen::Vector3d(t.rest.row(v))).transpose();
  }
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(M);
  if (solver.info() != Eigen::Success) return t;
  MatrixX3d X(n, 3);
  for (int c = 0; c < 3; ++c) X.col(c) = solver.solve(rhs.col(c));
  if (!X.allFinite()) return t;
  t.rest = std::move(X);
  t.carried = static_cast<int>(carried.size());
  return t;
}

}  // namespace sdslam
