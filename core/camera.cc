#include "core/camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sdslam {

bool Camera::Check(std::string* why) const {
  // Plausible values only: a calibration with an absurd number would let every frame fail to
  // initialise without a word. The margins are generous (any real camera passes).
  std::ostringstream s;
  const double size = std::max(width, height);
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide)
    s << "image size must be within 1.." << kMaxImageSide << " (" << width << "x" << height << ")";
  else if (!std::isfinite(fx) || !std::isfinite(fy) || !(fx > 0) || !(fy > 0))
    s << "focal lengths must be finite and > 0 (fx=" << fx << ", fy=" << fy << ")";
  else if (fx > 100 * size || fy > 100 * size || fx < 0.01 * size || fy < 0.01 * size)
    s << "focal lengths must be within 0.01..100 times the image size (fx=" << fx << ", fy=" << fy
      << ", image " << width << "x" << height << ")";
  else if (!std::isfinite(cx) || !std::isfinite(cy) || cx < -width || cx > 2.0 * width ||
           cy < -height || cy > 2.0 * height)
    s << "principal point must be finite and within an image size of the image (cx=" << cx
      << ", cy=" << cy << ", image " << width << "x" << height << ")";
  else if (!std::isfinite(k1) || !std::isfinite(k2) || !std::isfinite(k3) || !std::isfinite(p1) ||
           !std::isfinite(p2) || std::abs(k1) > 1e4 || std::abs(k2) > 1e4 || std::abs(k3) > 1e4 ||
           std::abs(p1) > 1e4 || std::abs(p2) > 1e4)
    s << "distortion coefficients must be finite and below 1e4 in magnitude (k1=" << k1
      << ", k2=" << k2 << ", p1=" << p1 << ", p2=" << p2 << ", k3=" << k3 << ")";
  else if (!std::isfinite(fps) || !(fps >= kMinFps) || fps > kMaxFps)
    s << "fps must be within " << kMinFps << ".." << kMaxFps << " (" << fps << ")";
  if (s.str().empty()) return true;
  if (why) *why = s.str();
  return false;
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

namespace {
Eigen::Vector2d Distort(const Camera& c, const Eigen::Vector2d& n) {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
  return {x * radial + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x),
          y * radial + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y};
}
}  // namespace

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& p) const {
  Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  if (HasDistortion()) n = Distort(*this, n);
  return {fx * n.x() + cx, fy * n.y() + cy};
}

Eigen::Vector2d Camera::PixelToNormalized(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d d((uv.x() - cx) / fx, (uv.y() - cy) / fy);
  if (!HasDistortion()) return d;
  Eigen::Vector2d n = d;
  for (int it = 0; it < 20; ++it) {  // fixed-point iteration, converges for moderate distortion
    const Eigen::Vector2d err = Distort(*this, n) - d;
    n -= err;
    if (err.squaredNorm() < 1e-24) break;
  }
  return n;
}

Eigen::Vector3d Camera::Unproject(const Eigen::Vector2d& uv, double z) const {
  const Eigen::Vector2d n = PixelToNormalized(uv);
  return {n.x() * z, n.y() * z, z};
}

Camera MakeDefaultCamera(int width, int height, double fps) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.8 * width;
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  c.fps = fps;
  return c;
}

}  // namespace sdslam
