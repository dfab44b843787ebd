#include "slam/relocalization/relocaliser.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/check.h"

namespace sdslam {

bool RelocalisationOptions::Check(std::string* why) const {
  return CheckNested(orb, "orb", why) &&
         CheckOption(max_candidates >= 1, "max_candidates must be >= 1", why) &&
         CheckOption(min_score_ratio >= 0 && min_score_ratio <= 1,
                     "min_score_ratio must be in [0, 1]", why) &&
         CheckOption(link_px > 0, "link_px must be > 0", why) &&
         CheckOption(max_distance >= 0 && max_distance <= 256, "max_distance must be in [0, 256]",
                     why) &&
         CheckOption(ratio > 0 && ratio <= 1, "ratio must be in (0, 1]", why) &&
         CheckOption(vocabulary_levels_up >= 0, "vocabulary_levels_up must be >= 0", why) &&
         CheckOption(min_matches >= 6, "min_matches must be >= 6", why) &&
         CheckOption(pnp_threshold_px > 0, "pnp_threshold_px must be > 0", why) &&
         CheckOption(pnp_iterations >= 1, "pnp_iterations must be >= 1", why) &&
         CheckOption(min_pnp_inliers >= 6, "min_pnp_inliers must be >= 6", why) &&
         CheckOption(min_inliers >= 6, "min_inliers must be >= 6", why) &&
         CheckOption(earlier_maps >= 0, "earlier_maps must be >= 0", why);
}

Relocaliser::Relocaliser(std::shared_ptr<const Vocabulary> vocabulary,
                         const RelocalisationOptions& options)
    : vocabulary_(std::move(vocabulary)), o_(options) {
  SDSLAM_CHECK(vocabulary_ && !vocabulary_->empty());
}

void Relocaliser::AddKeyframe(int keyframe, const OrbFeatures& features,
                              const std::vector<long>& point_of_feature) {
  SDSLAM_CHECK(static_cast<int>(point_of_feature.size()) == features.size());
  PlaceKeyframe k;
  k.keyframe = keyframe;
  for (int i = 0; i < features.size(); ++i)
    if (point_of_feature[i] >= 0) {
      k.descriptors.push_back(features.descriptor(i));
      k.points.push_back(point_of_feature[i]);
    }
  vocabulary_->Transform(k.descriptors, &k.fv, o_.vocabulary_levels_up);
  db_.Add(vocabulary_->Transform(features.descriptors()));
  keyframes_.push_back(std::move(k));
}

void Relocaliser::Clear() {
  db_.Clear();
  keyframes_.clear();
}

std::vector<RelocalisationCandidate> Relocaliser::Candidates(const OrbFeatures& frame) const {
  std::vector<RelocalisationCandidate> out;
  if (keyframes_.empty() || frame.size() == 0) return out;
  FeatureVector fv;
  const BowVector bow = vocabulary_->Transform(frame.descriptors(), &fv, o_.vocabulary_levels_up);
  const std::vector<PlaceMatch> ranked = db_.Query(bow, o_.max_candidates);
  if (ranked.empty()) return out;
  const double min_score = o_.min_score_ratio * ranked[0].score;
  for (const PlaceMatch& m : ranked) {
    if (m.score < min_score) break;
    const PlaceKeyframe& k = keyframes_[m.entry];
    RelocalisationCandidate c;
    c.keyframe = k.keyframe;
    c.score = m.score;
    // Within each vocabulary node both have features in: every keyframe feature takes its
    // closest frame feature when close and distinct enough; a frame feature claimed twice
    // goes to the closer.
    std::vector<int> best_of_feature(frame.size(), -1), best_distance(frame.size(), 257);
    size_t a = 0, b = 0;
    while (a < k.fv.size() && b < fv.size()) {
      if (k.fv[a].first < fv[b].first) {
        ++a;
      } else if (fv[b].first < k.fv[a].first) {
        ++b;
      } else {
        for (int ki : k.fv[a].second) {
          const BinaryDescriptor dk = ToBinary(k.descriptors.ptr<uint8_t>(ki));
          int best = -1, d1 = 257, d2 = 257;
          for (int fi : fv[b].second) {
            const int d = Hamming(dk, ToBinary(frame.descriptors().ptr<uint8_t>(fi)));
            if (d < d1) {
              d2 = d1;
              d1 = d;
              best = fi;
            } else if (d < d2) {
              d2 = d;
            }
          }
          if (best < 0 || d1 > o_.max_distance || d1 >= o_.ratio * d2) continue;
          if (d1 < best_distance[best]) {
            best_distance[best] = d1;
            best_of_feature[best] = ki;
          }
        }
        ++a;
        ++b;
      }
    }
    for (int f = 0; f < frame.size(); ++f)
      if (best_of_feature[f] >= 0) c.matches.emplace_back(k.points[best_of_feature[f]], f);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<long> LinkFeaturesToPoints(const OrbFeatures& features,
                                       const std::vector<std::pair<long, Eigen::Vector2d>>& points,
                                       double link_px, double scale_factor) {
  // Pairs (distance, feature, point) within reach, taken closest first.
  struct Pair {
    double d;
    int f;
    int p;
  };
  std::vector<Pair> pairs;
  const double reach = link_px * std::pow(scale_factor, 7);
  for (size_t p = 0; p < points.size(); ++p)
    for (int f : features.InWindow(points[p].second, reach)) {
      const double d = (features.uv(f) - points[p].second).norm();
      if (d <= link_px * std::pow(scale_factor, features.keypoint(f).octave))
        pairs.push_back({d, f, static_cast<int>(p)});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.d != y.d ? x.d < y.d : (x.f != y.f ? x.f < y.f : x.p < y.p);
  });
  std::vector<long> link(features.size(), -1);
  std::vector<char> point_used(points.size(), 0);
  for (const Pair& q : pairs) {
    if (link[q.f] >= 0 || point_used[q.p]) continue;
    link[q.f] = points[q.p].first;
    point_used[q.p] = 1;
  }
  return link;
}

PnpResult SolvePnpRansac(const std::vector<Eigen::Vector3d>& world,
                         const std::vector<Eigen::Vector2d>& normalized, double threshold,
                         int iterations, int min_inliers) {
  SDSLAM_CHECK(world.size() == normalized.size());
  PnpResult r;
  if (static_cast<int>(world.size()) < std::max(6, min_inliers)) return r;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t i = 0; i < world.size(); ++i) {
    object.emplace_back(world[i].x(), world[i].y(), world[i].z());
    image.emplace_back(normalized[i].x(), normalized[i].y());
  }
  cv::Mat rvec, tvec, inliers;
  cv::setRNGSeed(12345);  // solvePnPRansac draws from OpenCV's global generator: repeatable
  const bool ok = cv::solvePnPRansac(object, image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec,
                                     tvec, false, iterations, static_cast<float>(threshold), 0.999,
                                     inliers, cv::SOLVEPNP_EPNP);
  if (!ok || inliers.rows < min_inliers) return r;
  // Refined on the inliers (Levenberg-Marquardt).
  std::vector<cv::Point3d> in_obj;
  std::vector<cv::Point2d> in_img;
  for (int i = 0; i < inliers.rows; ++i) {
    in_obj.push_back(object[inliers.at<int>(i)]);
    in_img.push_back(image[inliers.at<int>(i)]);
  }
  cv::solvePnPRefineLM(in_obj, in_img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  cv::cv2eigen(R, Re);
  r.cam_from_world =
      Rigid3d(Re, Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
  // The inliers of the refined pose, in front of the camera.
  for (size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector3d pc = r.cam_from_world * world[i];
    if (pc.z() <= 0) continue;
    if ((pc.head<2>() / pc.z() - normalized[i]).norm() <= threshold)
      r.inliers.push_back(static_cast<int>(i));
  }
  r.ok = static_cast<int>(r.inliers.size()) >= min_inliers;
  return r;
}

}  // namespace sdslam
