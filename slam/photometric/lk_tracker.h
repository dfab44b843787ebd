// Pyramidal Lucas-Kanade on patches taken once from a reference image (a keyframe) and
// tracked into later frames (paper eq. 1-3). Bilinear interpolation, sub-pixel.
//
// Inverse-compositional in spirit: the geometric Jacobian is the reference patch's gradient,
// so the 2x2 geometric block of the Hessian is precomputed once per patch and level; the
// photometric unknowns (gain alpha, bias beta of eq. 2) are solved jointly in each
// Gauss-Newton step from sums over the samples the step takes anyway.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "slam/photometric/options.h"

namespace sdslam {

// The patch of a reference image around uv_ref, at every pyramid level: intensities and
// gradients, and the sums the tracker reuses in every step.
struct ReferencePatch {
  struct Level {
    std::vector<float> I, gx, gy;  // window x window, row-major
    double sI = 0, sII = 0;
    double gxx = 0, gxy = 0, gyy = 0;  // geometric Hessian (sum of g g^T)
    double sgx = 0, sgy = 0, sgxI = 0, sgyI = 0;
  };
  Eigen::Vector2d uv_ref = Eigen::Vector2d::Zero();
  int window = 0;
  std::vector<Level> levels;
};

// Takes the patch from a pyramid built with gradients. False when the patch does not fit in
// the full-resolution image.
bool MakeReferencePatch(const ImagePyramid& ref, const Eigen::Vector2d& uv_ref, int window,
                        int levels, ReferencePatch* patch);

enum class TrackStatus {
  kTracked,
  kLostOutOfImage,
  kLostNotConverged,
  kLostLowTexture,
  kRejectedSsim
};
const char* TrackStatusName(TrackStatus s);

struct TrackResult {
  TrackStatus status = TrackStatus::kLostNotConverged;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // tracked position, full-resolution pixels
  double gain = 1, bias = 0;  // I(x) ~ gain * J(x + d) + bias (eq. 2); LS fit for basic/opencv
  double ssim = 0;            // reference vs illumination-corrected tracked patch
  int iterations = 0;         // Gauss-Newton iterations over all levels
  bool tracked() const { return status == TrackStatus::kTracked; }
};

// Tracks one patch into `cur` (a pyramid; gradients not needed) starting at uv_init.
// For TrackerModel::kHomography, `cur_from_ref` (3x3, full-resolution pixels) warps the
// reference patch and predicts the position; the extra displacement starts at 0 and uv_init
// is not used. Not for TrackerModel::kOpenCv (see opencv_lk.h).
TrackResult TrackPatch(const ReferencePatch& patch, const ImagePyramid& cur,
                       const Eigen::Vector2d& uv_init, const Eigen::Matrix3d* cur_from_ref,
                       const TrackerOptions& options);

// SSIM of the patch against `cur` (level 0) at uv with the LS gain/bias correction; also
// returns that gain and bias.
double PatchSsim(const ReferencePatch& patch, const cv::Mat& cur, const Eigen::Vector2d& uv,
                 double* gain, double* bias);

// The plane-induced homography from the reference camera to the current one (paper eq. 3):
// H = K (R - t n^T / d) K^-1 with cur_from_ref = (R, t) and the plane n^T X + d = 0 in the
// reference camera frame: n the unit normal facing the camera, d > 0 the plane's distance.
Eigen::Matrix3d PlaneHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R,
                                const Eigen::Vector3d& t, const Eigen::Vector3d& n, double d);

// Eq. 3 from the local surface element: the rigid motion (Kabsch) of a triangle from its
// position in the reference camera frame to the current one, its plane in the reference frame.
// False for a degenerate triangle or one whose plane passes through the reference camera.
bool TriangleHomography(const Eigen::Matrix3d& K, const Eigen::Vector3d ref[3],
                        const Eigen::Vector3d cur[3], Eigen::Matrix3d* H);

}  // namespace sdslam
