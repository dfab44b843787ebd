// calib.yaml: OpenCV FileStorage YAML with ORB-SLAM2 / DefSLAM keys (Camera.fx, ...).
#pragma once

#include <string>

#include "core/camera.h"
#include "core/status.h"

namespace sdslam {

// Reads Camera.fx/fy/cx/cy/width/height (required), k1/k2/p1/p2/k3/fps (optional; fps
// defaults to 30). Unknown keys are ignored. Errors name the file and the key.
Status ReadCalib(const std::string& path, Camera* camera);
std::string FormatCalib(const Camera& camera);
Status WriteCalib(const std::string& path, const Camera& camera);

}  // namespace sdslam
