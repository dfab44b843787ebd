// References for judging deformable tracking where the truth is known (the SfT bench,
// `sdslam sft`): how well the template can represent the true surface in a frame (its floor),
// the camera error that floor allows, and the gauge a monocular estimator cannot fix (a rigid
// motion of camera and surface together changes no pixel).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/metrics/sim3.h"
#include "core/rigid3.h"
#include "slam/deformation/sft_optimizer.h"
#include "slam/deformation/template.h"

namespace sdslam {

struct TemplateFloor {
  bool ok = false;
  MatrixX3d X;       // #V x 3, world frame: the best node positions
  double rms_m = 0;  // RMS distance of the fitted points to the true ones, metres
};

// The node positions that best fit the true world positions `p_in_world[i]` of the embedded
// points `which[i]` (their barycentric coordinates fixed, as in the optimiser), by linear least
// squares with a membrane term of weight `membrane_weight` per edge so that nodes no point
// observes stay determined. Fails with fewer than 3 points.
TemplateFloor FitTemplateToPoints(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                                  const std::vector<int>& which,
                                  const std::vector<Eigen::Vector3d>& p_in_world,
                                  double membrane_weight = 1e-3);

// The camera pose alone (Levenberg-Marquardt on the reprojections, Ceres, dense QR) for the
// observations of points on the fixed nodes X (world), from *cam_from_world. False when Ceres
// finds no usable solution.
bool SolvePoseOnFixedNodes(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                           const std::vector<SftObservation>& observations, const MatrixX3d& X,
                           const Camera& camera, Rigid3d* cam_from_world);

// The gauge of one frame: the rigid motion (a Sim3 of scale 1) that brings the true positions
// of the points `which` closest to where they are on the template at rest, where the
// optimiser's pull toward rest holds it. False with fewer than 3 points.
bool GaugeMotion(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                 const std::vector<int>& which, const std::vector<Eigen::Vector3d>& p_in_world,
                 Sim3* gauge);

}  // namespace sdslam
