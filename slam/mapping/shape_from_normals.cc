#include "slam/mapping/shape_from_normals.h"

#include "core/check.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace sdslam {

namespace {

// Solves (A + eps I) x = b by LDLT; false when the factorisation fails.
bool SolveRegularised(Eigen::MatrixXd* A, const Eigen::VectorXd& b, double eps,
                      Eigen::VectorXd* x) {
  A->diagonal().array() += eps;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(*A);
  if (ldlt.info() != Eigen::Success) return false;
  *x = ldlt.solve(b);
  return x->allFinite();
}

}  // namespace

bool ShapeFromNormalsOptions::Check(std::string* why) const {
  return CheckOption(grid >= 1 && grid <= 64, "grid must be in 1..64", why) &&
         CheckOption(smoothness > 0, "smoothness must be > 0", why) &&
         CheckOption(min_points >= 3, "min_points must be >= 3", why) &&
         CheckOption(robust_rounds >= 0, "robust_rounds must be >= 0", why);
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
  const Eigen::MatrixXd R =
      o.smoothness * points.size() * grid_.BendingEnergy() / (extent * extent);
  // Iteratively reweighted least squares (Cauchy weights on each point's gradient residual):
  // NRSfM from noisy warps leaves some normals far off (the other root of the equations), and
  // a plain least-squares fit would tilt the whole surface toward them.
  std::vector<double> robust(points.size(), 1.0);
  double w[6][16];
  int idx[16];
  for (int round = 0; round < std::max(1, o.robust_rounds + 1); ++round) {
    Eigen::MatrixXd A = R;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
    for (size_t i = 0; i < points.size(); ++i) {
      const double wi = (weights.empty() ? 1.0 : weights[i]) * robust[i];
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
    if (!SolveRegularised(&A, b, 1e-12, &control_)) {
      s.message = "shape-from-normals normal equations are singular";
      return s;
    }
    if (round == o.robust_rounds) break;
    std::vector<double> res(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      grid_.Basis(points[i], 1, w, idx);
      Eigen::Vector2d g = Eigen::Vector2d::Zero();
      for (int a = 0; a < 16; ++a) g += Eigen::Vector2d(w[1][a], w[2][a]) * control_[idx[a]];
      res[i] = (g + k[i]).norm();
    }
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double c = std::max(2.0 * sorted[sorted.size() / 2], 1e-9);
    for (size_t i = 0; i < points.size(); ++i) robust[i] = 1.0 / (1.0 + std::pow(res[i] / c, 2));
  }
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

ShapeFromNormalsSummary DepthSurface::FitToDepths(const std::vector<Eigen::Vector2d>& points,
                                                  const std::vector<double>& depths,
                                                  const ShapeFromNormalsOptions& o) {
  ShapeFromNormalsSummary s;
  std::string why;
  if (!o.Check(&why)) {
    s.message = why;
    return s;
  }
  if (points.size() != depths.size() || static_cast<int>(points.size()) < o.min_points) {
    s.message =
        "too few points with depths for a surface fit (" + std::to_string(points.size()) + ")";
    return s;
  }
  for (double d : depths)
    if (!(d > 0) || !std::isfinite(d)) {
      s.message = "a depth is not positive";
      return s;
    }
  if (!CubicBSplineGrid::Covering(points, o.grid, &grid_)) {
    s.message = "the points cover no area";
    return s;
  }
  const int m = grid_.num_controls();
  // The bending energy of L over the square (made dimensionless by the square's area),
  // relative to the mean squared log-depth residual.
  Eigen::MatrixXd A =
      o.smoothness * points.size() * grid_.BendingEnergy() * grid_.extent() * grid_.extent();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
  double w[6][16];
  int idx[16];
  for (size_t i = 0; i < points.size(); ++i) {
    grid_.Basis(points[i], 0, w, idx);
    const double target = std::log(depths[i]);
    for (int a = 0; a < 16; ++a) {
      for (int c = 0; c < 16; ++c) A(idx[a], idx[c]) += w[0][a] * w[0][c];
      b[idx[a]] += w[0][a] * target;
    }
  }
  if (!SolveRegularised(&A, b, 1e-9, &control_)) {
    s.message = "surface fit normal equations are singular";
    return s;
  }
  offset_ = 0;
  double sse = 0;
  for (size_t i = 0; i < points.size(); ++i)
    sse += std::pow(LogDepth(points[i]) - std::log(depths[i]), 2);
  s.rms_gradient_residual = std::sqrt(sse / points.size());  // here: RMS log-depth residual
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

Eigen::Vector2d DepthSurface::K(const Eigen::Vector2d& x) const {
  double w[6][16];
  int idx[16];
  grid_.Basis(x, 1, w, idx);
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (int a = 0; a < 16; ++a) g += Eigen::Vector2d(w[1][a], w[2][a]) * control_[idx[a]];
  return -g;
}

double DepthSurface::Depth(const Eigen::Vector2d& x) const { return std::exp(LogDepth(x)); }

}  // namespace sdslam
