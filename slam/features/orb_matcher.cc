#include "slam/features/orb_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "core/check.h"
#include "core/status.h"

namespace sdslam {

bool OrbOptions::Check(std::string* why) const {
  return CheckInRange(features, 1, 100000, "features", why) &&
         CheckOption(scale_factor > 1 && scale_factor <= 2, "scale_factor must be in (1, 2]",
                     why) &&
         CheckInRange(levels, 1, 16, "levels", why) &&
         CheckOption(fast_threshold >= 1, "fast_threshold must be >= 1", why) &&
         CheckOption(min_fast_threshold >= 1 && min_fast_threshold <= fast_threshold,
                     "min_fast_threshold must be in [1, fast_threshold]", why) &&
         CheckInRange(edge_threshold, 3, 200, "edge_threshold", why) &&
         CheckInRange(spread_candidates, 1, 20, "spread_candidates", why);
}

std::vector<int> SpreadKeypoints(const std::vector<cv::KeyPoint>& kps, cv::Size size,
                                 const OrbOptions& o) {
  // ORB-SLAM's split of the features over the levels: n_l = N (1 - f) / (1 - f^L) f^l, f = 1/s.
  const double f = 1.0 / o.scale_factor;
  std::vector<int> share(o.levels);
  int assigned = 0;
  for (int l = 0; l < o.levels; ++l) {
    share[l] = l + 1 == o.levels
                   ? std::max(0, o.features - assigned)
                   : static_cast<int>(std::round(o.features * (1 - f) /
                                                 (1 - std::pow(f, o.levels)) * std::pow(f, l)));
    assigned += share[l];
  }
  std::vector<int> keep;
  for (int l = 0; l < o.levels; ++l) {
    if (share[l] <= 0) continue;
    // A grid of about share[l] square cells over the image.
    const double side = std::sqrt(static_cast<double>(size.area()) / share[l]);
    const int cols = std::max(1, static_cast<int>(std::ceil(size.width / side)));
    const int rows = std::max(1, static_cast<int>(std::ceil(size.height / side)));
    std::vector<std::vector<int>> cells(static_cast<size_t>(cols) * rows);
    for (int i = 0; i < static_cast<int>(kps.size()); ++i) {
      if (kps[i].octave != l) continue;
      const int cx = std::clamp(static_cast<int>(kps[i].pt.x / side), 0, cols - 1);
      const int cy = std::clamp(static_cast<int>(kps[i].pt.y / side), 0, rows - 1);
      cells[cy * cols + cx].push_back(i);
    }
    for (auto& c : cells)
      std::sort(c.begin(), c.end(), [&](int a, int b) {
        return std::tie(kps[a].response, b) > std::tie(kps[b].response, a);
      });
    int taken = 0;
    for (size_t round = 0; taken < share[l]; ++round) {
      bool any = false;
      for (const auto& c : cells)
        if (round < c.size() && taken < share[l]) {
          keep.push_back(c[round]);
          ++taken;
          any = true;
        }
      if (!any) break;
    }
  }
  std::sort(keep.begin(), keep.end());
  return keep;
}

bool OrbMatchOptions::Check(std::string* why) const {
  return CheckInRange(max_distance, 0, 256, "max_distance", why) &&
         CheckOption(ratio > 0 && ratio <= 1, "ratio must be in (0, 1]", why) &&
         CheckOption(scale_factor >= 1, "scale_factor must be >= 1", why);
}

// The pyramid levels an image has room for: OpenCV's ORB asserts when a level's image would be
// less than a pixel (a small image, or many levels of a large scale factor).
int UsableOrbLevels(cv::Size size, const OrbOptions& o) {
  int levels = 1;
  while (levels < o.levels &&
         std::min(size.width, size.height) / std::pow(o.scale_factor, levels) >= 1)
    ++levels;
  return levels;
}

OrbFeatures OrbFeatures::Extract(const cv::Mat& gray8, const cv::Mat& mask,
                                 const OrbOptions& options) {
  SDSLAM_CHECK(gray8.type() == CV_8UC1);
  OrbOptions o = options;
  o.levels = UsableOrbLevels(gray8.size(), options);
  cv::Mat allowed;
  if (!mask.empty()) allowed = mask == 0;  // ORB's mask: non-zero where features may be
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  auto detect = [&](int n, int threshold, const cv::Mat& where, std::vector<cv::KeyPoint>* k,
                    cv::Mat* d) {
    cv::Ptr<cv::ORB> orb =
        cv::ORB::create(n, static_cast<float>(o.scale_factor), o.levels, o.edge_threshold, 0, 2,
                        cv::ORB::HARRIS_SCORE, 31, threshold);
    k->clear();
    orb->detectAndCompute(gray8, where, *k, *d);
  };
  if (o.spread_candidates == 1) {
    for (int threshold : {o.fast_threshold, o.min_fast_threshold}) {
      detect(o.features, threshold, allowed, &kps, &desc);
      if (2 * static_cast<int>(kps.size()) >= o.features || threshold == o.min_fast_threshold)
        break;
    }
  } else {
    // ORB-SLAM's extractor: FAST at the threshold, the lower one only in the 30-pixel cells
    // where the first found nothing; then each level's share spread over the image.
    const int candidates = o.features * o.spread_candidates;
    detect(candidates, o.fast_threshold, allowed, &kps, &desc);
    constexpr int kFastCell = 30;
    cv::Mat empty =
        allowed.empty() ? cv::Mat(gray8.size(), CV_8UC1, cv::Scalar(255)) : allowed.clone();
    for (const cv::KeyPoint& k : kps) {
      const int cx = static_cast<int>(k.pt.x) / kFastCell * kFastCell,
                cy = static_cast<int>(k.pt.y) / kFastCell * kFastCell;
      empty(cv::Rect(cx, cy, kFastCell, kFastCell) & cv::Rect(0, 0, empty.cols, empty.rows)) = 0;
    }
    if (o.min_fast_threshold < o.fast_threshold && cv::countNonZero(empty) > 0) {
      std::vector<cv::KeyPoint> low;
      cv::Mat low_desc;
      detect(candidates, o.min_fast_threshold, empty, &low, &low_desc);
      kps.insert(kps.end(), low.begin(), low.end());
      if (!low_desc.empty()) desc.push_back(low_desc);
    }
    if (static_cast<int>(kps.size()) > o.features) {
      const std::vector<int> keep = SpreadKeypoints(kps, gray8.size(), o);
      std::vector<cv::KeyPoint> spread;
      cv::Mat spread_desc(static_cast<int>(keep.size()), 32, CV_8U);
      for (size_t k = 0; k < keep.size(); ++k) {
        spread.push_back(kps[keep[k]]);
        desc.row(keep[k]).copyTo(spread_desc.row(static_cast<int>(k)));
      }
      kps.swap(spread);
      desc = spread_desc;
    }
  }
  // ORB computes descriptors only where the pattern fits, which may drop keypoints.
  return OrbFeatures(std::move(kps), desc, gray8.size());
}

OrbFeatures::OrbFeatures(std::vector<cv::KeyPoint> keypoints, cv::Mat descriptors,
                         cv::Size image_size)
    : keypoints_(std::move(keypoints)), descriptors_(std::move(descriptors)) {
  SDSLAM_CHECK(descriptors_.rows == static_cast<int>(keypoints_.size()));
  SDSLAM_CHECK(descriptors_.empty() || (descriptors_.type() == CV_8U && descriptors_.cols == 32));
  BuildGrid(image_size);
}

void OrbFeatures::BuildGrid(cv::Size image_size) {
  cols_ = std::max(1, (image_size.width + kCell - 1) / kCell);
  rows_ = std::max(1, (image_size.height + kCell - 1) / kCell);
  grid_.assign(static_cast<size_t>(cols_) * rows_, {});
  for (int i = 0; i < size(); ++i) {
    const int cx = std::clamp(static_cast<int>(keypoints_[i].pt.x / kCell), 0, cols_ - 1);
    const int cy = std::clamp(static_cast<int>(keypoints_[i].pt.y / kCell), 0, rows_ - 1);
    grid_[cy * cols_ + cx].push_back(i);
  }
}

std::vector<int> OrbFeatures::InWindow(const Eigen::Vector2d& uv, double radius) const {
  std::vector<int> out;
  if (grid_.empty() || !std::isfinite(uv.x()) || !std::isfinite(uv.y())) return out;
  const int x0 = std::max(0, static_cast<int>(std::floor((uv.x() - radius) / kCell)));
  const int x1 = std::min(cols_ - 1, static_cast<int>(std::floor((uv.x() + radius) / kCell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((uv.y() - radius) / kCell)));
  const int y1 = std::min(rows_ - 1, static_cast<int>(std::floor((uv.y() + radius) / kCell)));
  const double r2 = radius * radius;
  for (int cy = y0; cy <= y1; ++cy)
    for (int cx = x0; cx <= x1; ++cx)
      for (int i : grid_[cy * cols_ + cx]) {
        const double dx = keypoints_[i].pt.x - uv.x(), dy = keypoints_[i].pt.y - uv.y();
        if (dx * dx + dy * dy <= r2) out.push_back(i);
      }
  return out;
}

int HammingDistance(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<int>(cv::norm(a, b, cv::NORM_HAMMING));
}

cv::Mat DistinctiveDescriptor(const std::vector<cv::Mat>& d) {
  if (d.empty()) return cv::Mat();
  const int n = static_cast<int>(d.size());
  int best = 0, best_median = std::numeric_limits<int>::max();
  for (int i = 0; i < n; ++i) {
    std::vector<int> dist;
    for (int j = 0; j < n; ++j)
      if (j != i) dist.push_back(HammingDistance(d[i], d[j]));
    if (dist.empty()) return d[0];
    std::nth_element(dist.begin(), dist.begin() + (dist.size() - 1) / 2, dist.end());
    const int median = dist[(dist.size() - 1) / 2];
    if (median < best_median) {
      best_median = median;
      best = i;
    }
  }
  return d[best];
}

std::vector<int> MatchByProjection(const OrbFeatures& f, const std::vector<ProjectionQuery>& q,
                                   double radius, const OrbMatchOptions& o,
                                   std::vector<char>* taken) {
  std::vector<int> match(q.size(), -1);
  SDSLAM_CHECK(!taken || taken->empty() || static_cast<int>(taken->size()) == f.size());
  auto is_taken = [&](int i) { return taken && !taken->empty() && (*taken)[i]; };
  // Each query's best feature in its window, by the distance and ratio tests.
  std::vector<std::tuple<int, int, int>> candidates;  // distance, query, feature
  for (size_t k = 0; k < q.size(); ++k) {
    if (q[k].descriptor.empty()) continue;
    int best = -1, d1 = 257, d2 = 257;
    const bool by_level = o.level_range >= 0 && q[k].octave >= 0;
    const double r = by_level ? radius * std::pow(o.scale_factor, q[k].octave) : radius;
    for (int i : f.InWindow(q[k].uv, r)) {
      if (is_taken(i)) continue;
      if (by_level && std::abs(f.keypoint(i).octave - q[k].octave) > o.level_range) continue;
      const int d = HammingDistance(q[k].descriptor, f.descriptor(i));
      if (d < d1) {
        d2 = d1;
        d1 = d;
        best = i;
      } else if (d < d2) {
        d2 = d;
      }
    }
    if (best < 0 || d1 > o.max_distance) continue;
    if (d2 <= 256 && d1 >= o.ratio * d2) continue;
    candidates.emplace_back(d1, static_cast<int>(k), best);
  }
  // A feature wanted by several points goes to the closest descriptor.
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> used(f.size(), 0);
  for (const auto& [d, k, i] : candidates) {
    if (used[i]) continue;
    used[i] = 1;
    match[k] = i;
  }
  // The rotation histogram: the change of keypoint angle, 30 bins; matches outside the three
  // fullest bins (the second and third only when at least a tenth of the first) are dropped.
  if (o.check_orientation) {
    constexpr int kBins = 30;
    std::array<std::vector<int>, kBins> bins;
    for (size_t k = 0; k < q.size(); ++k) {
      if (match[k] < 0 || q[k].angle < 0 || f.keypoint(match[k]).angle < 0) continue;
      double rot = q[k].angle - f.keypoint(match[k]).angle;
      if (rot < 0) rot += 360;
      int b = static_cast<int>(std::lround(rot * kBins / 360.0));
      if (b >= kBins) b = 0;
      bins[b].push_back(static_cast<int>(k));
    }
    std::array<int, kBins> order;
    for (int b = 0; b < kBins; ++b) order[b] = b;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return bins[a].size() > bins[b].size(); });
    const size_t top = bins[order[0]].size();
    for (int r = 0; r < kBins; ++r) {
      const bool keep = r == 0 || (r < 3 && bins[order[r]].size() * 10 >= top);
      if (!keep)
        for (int k : bins[order[r]]) match[k] = -1;
    }
  }
  if (taken && !taken->empty())
    for (int i : match)
      if (i >= 0) (*taken)[i] = 1;
  return match;
}

}  // namespace sdslam
