#include "slam/mapping/spline_warp.h"

#include "core/check.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace sdslam {

bool WarpOptions::Check(std::string* why) const {
  return CheckOption(grid >= 1 && grid <= 64, "grid must be in 1..64", why) &&
         CheckOption(smoothness > 0, "smoothness must be > 0", why) &&
         CheckOption(robust_iterations >= 1, "robust_iterations must be >= 1", why) &&
         CheckOption(huber_px > 0, "huber_px must be > 0", why) &&
         CheckOption(min_points >= 3, "min_points must be >= 3", why);
}

WarpFitSummary SplineWarp::Fit(const std::vector<Eigen::Vector2d>& src,
                               const std::vector<Eigen::Vector2d>& dst, const WarpOptions& o) {
  WarpFitSummary s;
  fitted_ = false;
  std::string why;
  if (!o.Check(&why)) {
    s.message = why;
    return s;
  }
  s.points = static_cast<int>(src.size());
  if (src.size() != dst.size() || static_cast<int>(src.size()) < o.min_points) {
    s.message = "too few correspondences for a warp (" + std::to_string(src.size()) + ", need " +
                std::to_string(o.min_points) + ")";
    return s;
  }
  if (!CubicBSplineGrid::Covering(src, o.grid, &grid_)) {
    s.message = "the correspondences cover no area";
    return s;
  }
  const double extent = grid_.extent();
  const int m = grid_.num_controls();
  // Bending energy: integral over the domain of |eta_xx|^2 + 2|eta_xy|^2 + |eta_yy|^2, the
  // same quadratic form for x and y.
  const Eigen::MatrixXd R = grid_.BendingEnergy();
  double w[6][16];
  int idx[16];
  // Normalise: the energy of the domain vs the mean residual, so `smoothness` is scale free.
  const double lambda = o.smoothness * std::pow(extent, 2) / src.size();
  std::vector<double> weight(src.size(), 1.0);
  for (int it = 0; it < o.robust_iterations; ++it) {
    // Stiff first, then down to the asked smoothness: a flexible warp would bend to fit an
    // outlier in the first round and never see it as one.
    const int last = o.robust_iterations - 1;
    const double stiffen = last > 0 ? std::pow(1e4, static_cast<double>(last - it) / last) : 1.0;
    Eigen::MatrixXd A = stiffen * lambda * src.size() * R;
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(m, 2);
    for (size_t k = 0; k < src.size(); ++k) {
      grid_.Basis(src[k], 0, w, idx);
      for (int a = 0; a < 16; ++a) {
        for (int c = 0; c < 16; ++c) A(idx[a], idx[c]) += weight[k] * w[0][a] * w[0][c];
        b.row(idx[a]) += weight[k] * w[0][a] * dst[k].transpose();
      }
    }
    A.diagonal().array() += 1e-9;  // control points no data reaches stay defined
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    if (ldlt.info() != Eigen::Success) {
      s.message = "warp normal equations are singular";
      return s;
    }
    control_ = ldlt.solve(b);
    fitted_ = true;
    // Huber weights first; in the later rounds gross outliers (beyond 3 thresholds) get no
    // weight at all, since even Huber's 1/r keeps pulling at 30-50 px errors.
    const bool hard = it + 1 >= (o.robust_iterations + 1) / 2;
    for (size_t k = 0; k < src.size(); ++k) {
      const double r = (Apply(src[k]) - dst[k]).norm();
      weight[k] = r <= o.huber_px ? 1.0 : (hard && r > 3 * o.huber_px ? 0.0 : o.huber_px / r);
    }
  }
  double sse = 0;
  for (size_t k = 0; k < src.size(); ++k) {
    const double r = (Apply(src[k]) - dst[k]).norm();
    if (r <= 3 * o.huber_px) {
      ++s.inliers;
      sse += r * r;
    }
  }
  s.rms_px = s.inliers ? std::sqrt(sse / s.inliers) : 0;
  s.ok = s.inliers >= o.min_points;
  if (!s.ok) s.message = "too few inliers after the robust fit (" + std::to_string(s.inliers) + ")";
  return s;
}

Eigen::Vector2d SplineWarp::Apply(const Eigen::Vector2d& x) const {
  double w[6][16];
  int idx[16];
  grid_.Basis(x, 0, w, idx);
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  for (int k = 0; k < 16; ++k) y += w[0][k] * control_.row(idx[k]).transpose();
  return y;
}

Eigen::Matrix2d SplineWarp::Jacobian(const Eigen::Vector2d& x) const {
  double w[6][16];
  int idx[16];
  grid_.Basis(x, 1, w, idx);
  Eigen::Matrix2d J = Eigen::Matrix2d::Zero();
  for (int k = 0; k < 16; ++k) {
    J.col(0) += w[1][k] * control_.row(idx[k]).transpose();
    J.col(1) += w[2][k] * control_.row(idx[k]).transpose();
  }
  return J;
}

void SplineWarp::SecondDerivatives(const Eigen::Vector2d& x, Eigen::Vector2d* xx,
                                   Eigen::Vector2d* xy, Eigen::Vector2d* yy) const {
  double w[6][16];
  int idx[16];
  grid_.Basis(x, 2, w, idx);
  xx->setZero();
  xy->setZero();
  yy->setZero();
  for (int k = 0; k < 16; ++k) {
    *xx += w[3][k] * control_.row(idx[k]).transpose();
    *xy += w[4][k] * control_.row(idx[k]).transpose();
    *yy += w[5][k] * control_.row(idx[k]).transpose();
  }
}

}  // namespace sdslam
