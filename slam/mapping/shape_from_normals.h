// Shape-from-normals: the smooth depth of a keyframe's surface whose normals are the NRSfM
// ones, up to scale. With k = -grad(rho) / rho, the log-depth L = log rho has gradient -k, so
// L is a bicubic B-spline over the keyframe's normalised image fitted to those gradients with
// a bending regulariser; the scale is fixed by setting the median depth at the points to 1.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slam/mapping/bspline_grid.h"

namespace sdslam {

struct ShapeFromNormalsOptions {
  int grid = 10;             // cells per side over the points' bounding box
  double smoothness = 1e-5;  // bending-energy weight relative to the gradient residuals
  int min_points = 10;
  int robust_rounds = 3;  // reweighted rounds against wrong normals (0: plain least squares)
  bool Check(std::string* why) const;
};

struct ShapeFromNormalsSummary {
  bool ok = false;
  std::string message;
  double rms_gradient_residual = 0;
};

class DepthSurface {
 public:
  // `points`: normalised coordinates; `k`: (k1, k2) per point; `weights`: per point (e.g. from
  // the NRSfM uncertainty), empty for all ones.
  ShapeFromNormalsSummary Fit(const std::vector<Eigen::Vector2d>& points,
                              const std::vector<Eigen::Vector2d>& k,
                              const std::vector<double>& weights,
                              const ShapeFromNormalsOptions& options);
  // Fits the log-depth directly to known depths (> 0) at the points, with the same bending
  // regulariser: a smooth surface through the map's current estimate, in its scale (no median
  // normalisation).
  ShapeFromNormalsSummary FitToDepths(const std::vector<Eigen::Vector2d>& points,
                                      const std::vector<double>& depths,
                                      const ShapeFromNormalsOptions& options);
  double Depth(const Eigen::Vector2d& x) const;  // relative z-depth (median 1 at the fitted points)
  Eigen::Vector3d Point(const Eigen::Vector2d& x) const {
    return Depth(x) * Eigen::Vector3d(x.x(), x.y(), 1);
  }
  // k = -grad(log depth) of the surface at x, as NRSfM defines it.
  Eigen::Vector2d K(const Eigen::Vector2d& x) const;

 private:
  double LogDepth(const Eigen::Vector2d& x) const;
  CubicBSplineGrid grid_;
  Eigen::VectorXd control_;
  double offset_ = 0;
};

}  // namespace sdslam
