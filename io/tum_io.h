// TUM trajectory text: "timestamp tx ty tz qx qy qz qw" per line, T_world_cam, '#' comments.
#pragma once

#include <string>
#include <vector>

#include "core/rigid3.h"
#include "core/status.h"

namespace sdslam {

struct StampedPose {
  double timestamp = 0;
  Rigid3d world_from_cam;
};

std::string FormatTumLine(double timestamp, const Rigid3d& world_from_cam);
Status ReadTumTrajectory(const std::string& path, std::vector<StampedPose>* poses);

}  // namespace sdslam
