// Pinhole camera with OpenCV's radial-tangential distortion (k1, k2, p1, p2, k3).
// Pixel (0,0) is the centre of the top-left pixel; camera frame x right, y down, z forward.
#pragma once

#include <string>

#include <Eigen/Core>

namespace sdslam {

struct Camera {
  // Bounds Check() enforces besides positivity (see camera.cc).
  static constexpr int kMaxImageSide = 20000;
  static constexpr double kMinFps = 1e-3, kMaxFps = 1e5;

  double fx = 0, fy = 0;                          // focal lengths, pixels, > 0
  double cx = 0, cy = 0;                          // principal point, pixels
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  // OpenCV distortion coefficients
  int width = 0, height = 0;                      // image size, pixels, > 0
  double fps = 30;                                // frames per second, kMinFps..kMaxFps

  bool Check(std::string* why) const;
  bool HasDistortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
  Eigen::Matrix3d K() const;

  // Projection of a camera-frame point (z > 0) to pixels, with distortion.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_in_cam) const;
  // Undistorted normalised coordinates (x/z, y/z) of a pixel (iterative inverse of distortion).
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& uv) const;
  // The camera-frame point at z-depth `z` seen at pixel uv.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& uv, double z) const;
  bool InImage(const Eigen::Vector2d& uv, double border = 0) const {
    return uv.x() >= border && uv.y() >= border && uv.x() <= width - 1 - border &&
           uv.y() <= height - 1 - border;
  }
};

// The generator's camera for a W x H image: square pixels, f = 0.8 W, centred, no distortion.
Camera MakeDefaultCamera(int width, int height, double fps);

}  // namespace sdslam
