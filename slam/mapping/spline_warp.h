// SplineWarp: a smooth 2D-to-2D image warp (a keyframe to a covisible keyframe) as a tensor
// product of uniform cubic B-splines on a control grid, fitted robustly to point
// correspondences with a bending-energy regulariser; it gives the first and second
// derivatives the NRSfM of Parashar et al. needs at every point.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slam/mapping/bspline_grid.h"

namespace sdslam {

struct WarpOptions {
  int grid = 10;             // B-spline cells per side over the points' bounding box, 1..64
  double smoothness = 1e-4;  // weight of the bending energy (integral of |d2 eta|^2), relative
                             // to the mean squared residual in pixels^2; > 0
  int robust_iterations =
      5;                  // reweighted rounds (Huber, then hard rejection; stiff to flexible), >= 1
  double huber_px = 2.0;  // Huber threshold, pixels
  int min_points = 12;    // fewer correspondences: the fit fails
  bool Check(std::string* why) const;
};

struct WarpFitSummary {
  bool ok = false;
  std::string message;
  int points = 0, inliers = 0;  // inliers: residual below 3 Huber thresholds
  double rms_px = 0;            // over the inliers
};

class SplineWarp {
 public:
  // Fits eta with eta(src_k) ~ dst_k.
  WarpFitSummary Fit(const std::vector<Eigen::Vector2d>& src,
                     const std::vector<Eigen::Vector2d>& dst, const WarpOptions& options);
  bool fitted() const { return fitted_; }

  Eigen::Vector2d Apply(const Eigen::Vector2d& x) const;
  // d eta / d x (2x2: rows are the output coordinates).
  Eigen::Matrix2d Jacobian(const Eigen::Vector2d& x) const;
  // Second derivatives: eta_xx, eta_xy, eta_yy (each a 2-vector).
  void SecondDerivatives(const Eigen::Vector2d& x, Eigen::Vector2d* xx, Eigen::Vector2d* xy,
                         Eigen::Vector2d* yy) const;

 private:
  bool fitted_ = false;
  CubicBSplineGrid grid_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> control_;  // n^2 x 2
};

}  // namespace sdslam
