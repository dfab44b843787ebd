// Per-frame scale fits of docs/metrics.md: a monocular estimate P (any scale) against
// ground truth Q, both in the camera frame, s = argmin over the protocol's criterion of Q ~ s P.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace sdslam {

struct ScaleFit {
  bool ok = false;     // false when there are too few points or the fit is degenerate
  double scale = 0;    // Q ~ scale * P
  double error_m = 0;  // the protocol's per-frame error, metres
  int n_used = 0;      // points in the error
  int n_inliers = 0;   // points in the final scale fit
};

struct SdDefSlamScaleOptions {
  double inlier_sigmas = 2.5;  // inliers: residual < inlier_sigmas x robust std. dev.
  int max_hypotheses = 500;    // scale hypotheses z(Q)/z(P) tried (evenly spread when more points)
};

struct NrSlamScaleOptions {
  double iqr_factor = 1.5;     // drop depth residuals above Q3 + iqr_factor x IQR
  double keep_fraction = 0.9;  // then keep the best fraction
  int iterations = 5;          // Gauss-Newton rounds (re-selecting the points each round)
};

using PointList = std::vector<Eigen::Vector3d>;

// rmse: closed-form least squares over all points; error = RMS of |Q - sP|.
ScaleFit FitScaleRmse(const PointList& P, const PointList& Q);
// sd-defslam: least-median-of-squares scale from hypotheses z(Q_i)/z(P_i), inliers under
// inlier_sigmas robust std. devs., depth-only least squares over inliers; error = MEAN |Q - sP|
// over all points (what that code calls RMSE).
ScaleFit FitScaleSdDefSlam(const PointList& P, const PointList& Q, const SdDefSlamScaleOptions& o);
// nr-slam: depth-only residuals, IQR outlier rejection, best keep_fraction, Gauss-Newton on
// the scale; error = RMS of the kept points' 3D errors.
ScaleFit FitScaleNrSlam(const PointList& P, const PointList& Q, const NrSlamScaleOptions& o);

}  // namespace sdslam
