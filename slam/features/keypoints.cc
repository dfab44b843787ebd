#include "slam/features/keypoints.h"

#include "core/check.h"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace sdslam {

bool KeypointOptions::Check(std::string* why) const {
  return CheckOption(max_points >= 0, "max_points must be >= 0", why) &&
         CheckOption(fast_threshold >= 1 && fast_threshold <= 200,
                     "fast_threshold must be in 1..200", why) &&
         CheckOption(border >= 3, "border must be >= 3 pixels", why) &&
         CheckOption(min_distance >= 1, "min_distance must be >= 1 pixel", why) &&
         CheckOption(buckets >= 1 && buckets <= 64, "buckets must be in 1..64", why) &&
         CheckOption(mask_margin >= 0, "mask_margin must be >= 0", why);
}

std::vector<Eigen::Vector2d> DetectKeypoints(const cv::Mat& gray8, const cv::Mat& mask,
                                             const std::vector<Eigen::Vector2d>& existing,
                                             const KeypointOptions& o) {
  std::vector<Eigen::Vector2d> out;
  if (gray8.empty() || o.max_points == 0) return out;
  CV_Assert(gray8.type() == CV_8UC1);
  cv::Mat blocked;
  if (!mask.empty()) {
    CV_Assert(mask.type() == CV_8UC1 && mask.size() == gray8.size());
    if (o.mask_margin > 0)
      cv::dilate(mask, blocked,
                 cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                           cv::Size(2 * o.mask_margin + 1, 2 * o.mask_margin + 1)));
    else
      blocked = mask;
  }
  // Occupancy on a grid of min_distance cells: a cell and its 8 neighbours hold at most the
  // points within about min_distance.
  const double cell = o.min_distance;
  const int gw = static_cast<int>(std::ceil(gray8.cols / cell)) + 1,
            gh = static_cast<int>(std::ceil(gray8.rows / cell)) + 1;
  std::vector<std::vector<Eigen::Vector2d>> occupied(static_cast<size_t>(gw) * gh);
  auto cell_of = [&](const Eigen::Vector2d& p) {
    const int cx = std::clamp(static_cast<int>(p.x() / cell), 0, gw - 1),
              cy = std::clamp(static_cast<int>(p.y() / cell), 0, gh - 1);
    return std::pair<int, int>(cx, cy);
  };
  auto is_free = [&](const Eigen::Vector2d& p) {
    const auto [cx, cy] = cell_of(p);
    for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, gh - 1); ++y)
      for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, gw - 1); ++x)
        for (const auto& q : occupied[static_cast<size_t>(y) * gw + x])
          if ((q - p).squaredNorm() < cell * cell) return false;
    return true;
  };
  auto occupy = [&](const Eigen::Vector2d& p) {
    const auto [cx, cy] = cell_of(p);
    occupied[static_cast<size_t>(cy) * gw + cx].push_back(p);
  };
  for (const auto& p : existing) occupy(p);

  std::vector<cv::KeyPoint> corners;
  for (int threshold = o.fast_threshold;; threshold /= 2) {
    corners.clear();
    cv::FAST(gray8, corners, threshold, true);
    if (static_cast<int>(corners.size()) >= 4 * o.max_points || threshold <= 3) break;
  }
  // Strongest first; ties by position so the order is deterministic.
  std::sort(corners.begin(), corners.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    if (a.response != b.response) return a.response > b.response;
    if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
    return a.pt.x < b.pt.x;
  });
  const int per_bucket =
      std::max(1, (o.max_points + o.buckets * o.buckets - 1) / (o.buckets * o.buckets));
  std::vector<int> in_bucket(static_cast<size_t>(o.buckets) * o.buckets, 0);
  // Two passes: first at most per_bucket per bucket (spread), then the strongest of the rest.
  for (int pass = 0; pass < 2 && static_cast<int>(out.size()) < o.max_points; ++pass) {
    for (const cv::KeyPoint& k : corners) {
      if (static_cast<int>(out.size()) >= o.max_points) break;
      const Eigen::Vector2d p(k.pt.x, k.pt.y);
      if (p.x() < o.border || p.y() < o.border || p.x() > gray8.cols - 1 - o.border ||
          p.y() > gray8.rows - 1 - o.border)
        continue;
      if (!blocked.empty() && blocked.at<uint8_t>(static_cast<int>(p.y()), static_cast<int>(p.x())))
        continue;
      const int bx = std::min(static_cast<int>(p.x() * o.buckets / gray8.cols), o.buckets - 1),
                by = std::min(static_cast<int>(p.y() * o.buckets / gray8.rows), o.buckets - 1);
      int& count = in_bucket[static_cast<size_t>(by) * o.buckets + bx];
      if (pass == 0 && count >= per_bucket) continue;
      if (!is_free(p)) continue;
      occupy(p);
      ++count;
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace sdslam
