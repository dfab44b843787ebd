#include "slam/deformation/sft_references.h"

#include <cmath>

#include <ceres/ceres.h>
#include <Eigen/Sparse>

#include "slam/deformation/energies.h"

namespace sdslam {

TemplateFloor FitTemplateToPoints(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                                  const std::vector<int>& which,
                                  const std::vector<Eigen::Vector3d>& p_in_world,
                                  double membrane_weight) {
  TemplateFloor fit;
  const int nv = tmpl.num_nodes();
  const int m = static_cast<int>(which.size());
  if (m < 3 || p_in_world.size() != which.size()) return fit;
  std::vector<Eigen::Triplet<double>> trip;
  for (int i = 0; i < m; ++i) {
    const EmbeddedPoint& e = points[which[i]];
    for (int k = 0; k < 3; ++k) trip.emplace_back(i, tmpl.F(e.face, k), e.bary[k]);
  }
  for (size_t k = 0; k < tmpl.edges.size(); ++k) {
    trip.emplace_back(m + static_cast<int>(k), tmpl.edges[k][0], membrane_weight);
    trip.emplace_back(m + static_cast<int>(k), tmpl.edges[k][1], -membrane_weight);
  }
  Eigen::SparseMatrix<double> A(m + static_cast<int>(tmpl.edges.size()), nv);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(A.rows(), 3);
  for (int i = 0; i < m; ++i) b.row(i) = p_in_world[i].transpose();
  const Eigen::SparseMatrix<double> AtA = A.transpose() * A;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(AtA);
  if (ldlt.info() != Eigen::Success) return fit;
  const Eigen::MatrixXd X = ldlt.solve(A.transpose() * b);
  fit.rms_m = std::sqrt(((A * X).topRows(m) - b.topRows(m)).squaredNorm() / m);
  fit.X = X;
  fit.ok = true;
  return fit;
}

bool SolvePoseOnFixedNodes(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                           const std::vector<SftObservation>& observations, const MatrixX3d& X,
                           const Camera& cam, Rigid3d* cam_from_world) {
  const int nv = tmpl.num_nodes();
  std::vector<double> nodes(3 * static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) nodes[3 * v + k] = X(v, k);
  double pose[7];
  PoseToBlock(*cam_from_world, pose);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  PoseManifold manifold;
  problem.AddParameterBlock(pose, 7, &manifold);
  for (int v = 0; v < nv; ++v) problem.AddParameterBlock(&nodes[3 * v], 3);
  for (const SftObservation& ob : observations) {
    const EmbeddedPoint& e = points[ob.point];
    problem.AddResidualBlock(new ReprojectionCost(cam, e.bary, ob.uv), nullptr, pose,
                             &nodes[3 * tmpl.F(e.face, 0)], &nodes[3 * tmpl.F(e.face, 1)],
                             &nodes[3 * tmpl.F(e.face, 2)]);
  }
  for (int v = 0; v < nv; ++v) problem.SetParameterBlockConstant(&nodes[3 * v]);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 20;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  *cam_from_world = PoseFromBlock(pose);
  return true;
}

bool GaugeMotion(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                 const std::vector<int>& which, const std::vector<Eigen::Vector3d>& p_in_world,
                 Sim3* gauge) {
  if (which.size() < 3 || p_in_world.size() != which.size()) return false;
  std::vector<Eigen::Vector3d> at_rest;
  for (int i : which) at_rest.push_back(PointOnMesh(tmpl.F, tmpl.V_rest, points[i]));
  return AlignUmeyama(p_in_world, at_rest, false, gauge);
}

}  // namespace sdslam
