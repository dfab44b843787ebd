// Similarity alignment (Umeyama 1991): dst ~ scale * R * src + t, least squares, closed form.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace sdslam {

struct Sim3 {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return scale * (R * p) + t; }
};

// Needs at least 3 non-collinear point pairs; returns false otherwise.
bool AlignUmeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                  bool with_scale, Sim3* sim3);

}  // namespace sdslam
