#include "core/plane_fit.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace sdslam {

PlaneFit FitPlane(const std::vector<Eigen::Vector3d>& points) {
  PlaneFit f;
  if (points.size() < 3) return f;
  for (const auto& x : points) f.centroid += x;
  f.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& x : points) C += (x - f.centroid) * (x - f.centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  if (es.info() != Eigen::Success || es.eigenvalues()(1) <= 0) return f;
  f.normal = es.eigenvectors().col(0);
  f.rms = std::sqrt(std::max(0.0, es.eigenvalues()(0)) / points.size());
  f.ok = true;
  return f;
}

double AngleBetweenPlanes(const PlaneFit& a, const PlaneFit& b) {
  if (!a.ok || !b.ok) return 0;
  return std::acos(std::min(1.0, std::abs(a.normal.dot(b.normal)))) * 180 / M_PI;
}

}  // namespace sdslam
