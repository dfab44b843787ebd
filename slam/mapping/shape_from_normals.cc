#include "slam/mapping/shape_from_normals.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace sdslam {

bool ShapeFromNormalsOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (grid < 1 || grid > 64) return fail("shape-from-normals grid out of range 1..64");
  if (!(smoothness > 0)) return fail("shape-from-normals smoothness must be > 0");
  if (min_points < 3) return fail("min points must be >= 3");
  return true;
}

ShapeFromNormalsSummary DepthSurface::Fit(const std::vector<Eigen::Vector2d>& points,
                                          const std::vector<Eigen::Vector2d>& k,
                                          const std::vector<double>& weights,
                                          const ShapeFromNormalsOptions& o) {
  ShapeFromNormalsSummary s;
  std::string why;
  if (!o.Check(&why)) {
    s.message = why;
    return s;
  }
  if (points.size() != k.size() || static_cast<int>(points.size()) < o.min_points ||
      (!weights.empty() && weights.size() != points.size())) {
    s.message = "too few points with normals for shape-from-normals (" +
                std::to_string(points.size()) + ")";
    return s;
  }
  if (!CubicBSplineGrid::Covering(points, o.grid, &grid_)) {
    s.message = "the points cover no area";
    return s;
  }
  const double extent = grid_.extent();
  const int m = grid_.num_controls();
  Eigen::MatrixXd A = o.smoothness * points.size() * grid_.BendingEnergy() / (extent * extent);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
  double w[6][16];
  int idx[16];
  for (size_t i = 0; i < points.size(); ++i) {
    const double wi = weights.empty() ? 1.0 : weights[i];
    grid_.Basis(points[i], 1, w, idx);
    for (int d = 1; d <= 2; ++d) {  // dL/dx = -k1, dL/dy = -k2
      const double target = -k[i][d - 1];
      for (int a = 0; a < 16; ++a) {
        for (int c = 0; c < 16; ++c) A(idx[a], idx[c]) += wi * w[d][a] * w[d][c];
        b[idx[a]] += wi * w[d][a] * target;
      }
    }
    // The gauge (L is defined up to a constant): a weak pull of L toward 0 at the points.
    for (int a = 0; a < 16; ++a)
      for (int c = 0; c < 16; ++c) A(idx[a], idx[c]) += 1e-6 * wi * w[0][a] * w[0][c];
  }
  A.diagonal().array() += 1e-12;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success) {
    s.message = "shape-from-normals normal equations are singular";
    return s;
  }
  control_ = ldlt.solve(b);
  offset_ = 0;
  std::vector<double> logd;
  double sse = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    logd.push_back(LogDepth(points[i]));
    grid_.Basis(points[i], 1, w, idx);
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (int a = 0; a < 16; ++a) g += Eigen::Vector2d(w[1][a], w[2][a]) * control_[idx[a]];
    sse += (g + k[i]).squaredNorm();
  }
  std::nth_element(logd.begin(), logd.begin() + logd.size() / 2, logd.end());
  offset_ = -logd[logd.size() / 2];  // median depth 1
  s.rms_gradient_residual = std::sqrt(sse / points.size());
  s.ok = true;
  return s;
}

double DepthSurface::LogDepth(const Eigen::Vector2d& x) const {
  double w[6][16];
  int idx[16];
  grid_.Basis(x, 0, w, idx);
  double L = offset_;
  for (int a = 0; a < 16; ++a) L += w[0][a] * control_[idx[a]];
  return L;
}

double DepthSurface::Depth(const Eigen::Vector2d& x) const { return std::exp(LogDepth(x)); }

}  // namespace sdslam
