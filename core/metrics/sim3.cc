#include "core/metrics/sim3.h"

#include <Eigen/LU>
#include <Eigen/SVD>

namespace sdslam {

bool AlignUmeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                  bool with_scale, Sim3* out) {
  const size_t n = src.size();
  if (n < 3 || dst.size() != n) return false;
  Eigen::Vector3d ms = Eigen::Vector3d::Zero(), md = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    ms += src[i];
    md += dst[i];
  }
  ms /= n;
  md /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double var_s = 0;
  for (size_t i = 0; i < n; ++i) {
    cov += (dst[i] - md) * (src[i] - ms).transpose();
    var_s += (src[i] - ms).squaredNorm();
  }
  cov /= n;
  var_s /= n;
  if (!(var_s > 1e-18)) return false;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  if (d(1) < 1e-12 * std::max(1.0, d(0))) return false;  // collinear: rotation undetermined
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if ((svd.matrixU().determinant() * svd.matrixV().determinant()) < 0) S(2, 2) = -1;
  out->R = svd.matrixU() * S * svd.matrixV().transpose();
  out->scale = with_scale ? (d.asDiagonal() * S).trace() / var_s : 1.0;
  out->t = md - out->scale * out->R * ms;
  return true;
}

}  // namespace sdslam
