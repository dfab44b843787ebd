// gmock matchers for poses and meshes that say by how much they differ.
#pragma once

#include <gmock/gmock.h>

#include <Eigen/Geometry>
#include <sstream>

#include "core/mesh.h"
#include "core/rigid3.h"

namespace sdslam::testing {

// A pose within `max_angle_rad` and `max_translation` of `expected`.
MATCHER_P3(PoseNear, expected, max_angle_rad, max_translation, "") {
  const double angle = arg.rotation.angularDistance(expected.rotation);
  const double dt = (arg.translation - expected.translation).norm();
  *result_listener << "differs by " << angle << " rad and " << dt << " in translation";
  return angle <= max_angle_rad && dt <= max_translation;
}

// Vertices (#V x 3) within `tol` of `expected`, vertex by vertex.
MATCHER_P2(VerticesNear, expected, tol, "") {
  if (arg.rows() != expected.rows() || arg.cols() != expected.cols()) {
    *result_listener << "has " << arg.rows() << " x " << arg.cols() << " against "
                     << expected.rows() << " x " << expected.cols();
    return false;
  }
  Eigen::Index worst = 0;
  const double err = (arg - expected).rowwise().norm().maxCoeff(&worst);
  *result_listener << "differs by up to " << err << " (vertex " << worst << ")";
  return err <= tol;
}

}  // namespace sdslam::testing
