// Isometric NRSfM with infinitesimal planarity (Parashar, Pizarro, Bartoli, TPAMI 2017): the
// normal of every point of a reference keyframe from the warps to its covisible keyframes.
//
// In normalised coordinates x = (u, v) of a view, a surface point is rho(x) (u, v, 1) and
// k = (k1, k2) = -grad(rho) / rho; its normal is (k1, k2, 1 - k1 u - k2 v). Under
// infinitesimal planarity the Christoffel symbols of the surface's metric are linear in k
// (G^1_11 = -2 k1, G^1_12 = -k2, G^2_12 = -k1, G^2_22 = -2 k2, the others 0); an isometry
// preserves the metric and the connection, so through a warp eta (reference -> other view,
// normalised coordinates) the other view's k' is linear in k, and the two metric tensors,
// proportional with an unknown depth ratio, give two polynomial equations in (k1, k2) per
// view pair. Each point is solved by least squares over its pairs from several starts.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "slam/mapping/spline_warp.h"

namespace sdslam {

struct NrsfmOptions {
  double k_range = 3.0;     // multi-start grid over [-k_range, k_range]^2 (normalised units)
  int starts_per_side = 7;  // starts along each axis
  int refine_starts = 49;   // Levenberg-Marquardt from this many starts of lowest cost (all: 49)
  int iterations = 30;      // Gauss-Newton iterations per start
  double max_residual =
      0.02;  // points whose final residual (RMS of the normalised equations) exceeds
             // this fail; it grows with curvature (infinitesimal planarity)
  // Points whose uncertainty (the standard deviation of k along its worst direction, from the
  // residuals' variance and the Gauss-Newton Hessian) exceeds this fail too: k is then poorly
  // determined (weak warps, nearly degenerate motion). Its effect: docs/mapping.md.
  double max_uncertainty = 0.1;
  bool Check(std::string* why) const;
};

struct NrsfmPoint {
  bool ok = false;
  Eigen::Vector2d k = Eigen::Vector2d::Zero();
  Eigen::Vector3d normal =
      Eigen::Vector3d::UnitZ();  // unit, camera frame of the reference, facing it
  double residual = 0;           // RMS of the equations at the solution
  double uncertainty = 0;        // standard deviation of k along its worst direction
};

struct NrsfmSummary {
  bool ok = false;
  std::string message;
  int points = 0, solved = 0;
};

// `points`: normalised coordinates in the reference keyframe; `warps[j]`: reference -> view j
// in normalised coordinates. Needs at least two warps.
NrsfmSummary SolveNormals(const std::vector<Eigen::Vector2d>& points,
                          const std::vector<SplineWarp>& warps, const NrsfmOptions& options,
                          std::vector<NrsfmPoint>* out);

// The whole step from correspondences: a robust warp from the reference view to each other
// view (the same points in every view, normalised coordinates; the warp's pixel thresholds
// converted with the focal length fx), a check that the views differ, then SolveNormals.
struct ViewsNrsfm {
  std::vector<NrsfmPoint> normals;  // per point of the reference view
  std::vector<double> warp_rms_px;  // per warp fitted
  std::vector<SplineWarp> warps;    // reference -> each view, normalised coordinates
  NrsfmSummary summary;             // of SolveNormals, when it ran
  int failed_view = -1;             // the view whose warp could not be fitted
  std::string message;              // why it failed
};
bool NormalsFromViews(const std::vector<Eigen::Vector2d>& x0,
                      const std::vector<std::vector<Eigen::Vector2d>>& views, double fx,
                      const WarpOptions& warp, const NrsfmOptions& nrsfm, ViewsNrsfm* out);

// The unit normal (k1, k2, 1 - k1 u - k2 v) at normalised x, facing the camera.
Eigen::Vector3d NormalFromK(const Eigen::Vector2d& x, const Eigen::Vector2d& k);

// The two residuals of one view pair at one point for a given k (exposed for tests).
Eigen::Vector2d IsometryResiduals(const Eigen::Vector2d& x, const Eigen::Vector2d& k,
                                  const Eigen::Vector2d& y, const Eigen::Matrix2d& J,
                                  const Eigen::Vector2d& hxx, const Eigen::Vector2d& hxy,
                                  const Eigen::Vector2d& hyy);

// The same residuals and their derivatives with respect to k (D, 2x2), for the solver and the
// Jacobian test.
Eigen::Vector2d IsometryResidualsJacobian(const Eigen::Vector2d& x, const Eigen::Vector2d& k,
                                          const Eigen::Vector2d& y, const Eigen::Matrix2d& J,
                                          const Eigen::Vector2d& hxx, const Eigen::Vector2d& hxy,
                                          const Eigen::Vector2d& hyy, Eigen::Matrix2d* D);

}  // namespace sdslam
