// The least-squares plane through a set of 3D points: its centroid, its normal (the smallest
// principal direction) and the RMS distance of the points from it.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace sdslam {

struct PlaneFit {
  bool ok = false;  // at least 3 points, not all on one line
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
  double rms = 0;                                     // of the points' distances to the plane
};

PlaneFit FitPlane(const std::vector<Eigen::Vector3d>& points);

// The angle (deg, 0..90) between two fitted planes; 0 when either fit failed.
double AngleBetweenPlanes(const PlaneFit& a, const PlaneFit& b);

}  // namespace sdslam
