// ORB features and their matching by projection: the data association of the DefSLAM
// baseline (`sdslam run --mode defslam`, docs/system.md). Features are OpenCV's ORB (an image
// pyramid, oriented FAST, rotated BRIEF), masked; a map point with a predicted position takes
// the feature within a search window whose descriptor is closest in Hamming distance, when
// that distance is small enough, clearly smaller than the second best (ratio test) and its
// change of orientation agrees with most other matches' (ORB-SLAM's rotation histogram, which
// DefSLAM keeps). Each feature goes to one point at most: the closer descriptor wins.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace sdslam {

// The extractor (DefSLAM's settings files: 1000 features, 8 levels, factor 1.2, FAST 20 / 7).
struct OrbOptions {
  int features = 1000;        // per image at most, >= 1
  double scale_factor = 1.2;  // between pyramid levels, > 1
  int levels = 8;             // >= 1
  int fast_threshold = 20;    // >= 1
  // ... and the lower threshold the image is searched with when the first finds fewer than
  // half of `features` (ORB-SLAM's minThFAST 7, which it applies per cell; here per image).
  int min_fast_threshold = 7;  // in [1, fast_threshold]
  int edge_threshold = 19;     // pixels kept free at the border (ORB-SLAM's 19), >= 3
  // Spread the features over the image as ORB-SLAM's extractor does (its quadtree keeps the
  // best corner of each region of each level) instead of OpenCV's strongest per level: when
  // > 1, this many times `features` candidates are detected and each level keeps its share
  // (ORB-SLAM's geometric split) spread over a grid of that many cells, the strongest in each
  // cell first. 1: OpenCV's choice.
  int spread_candidates = 1;  // in [1, 20]
  bool Check(std::string* why) const;
};

// The features to keep of `keypoints` (indices), spread as OrbOptions::spread_candidates says:
// per pyramid level its share of `features` (ORB-SLAM's n_l proportional to scale_factor^-l),
// chosen over a grid of about that many cells on the image, one per cell by response, then
// round after round the next best of each cell until the share is met.
std::vector<int> SpreadKeypoints(const std::vector<cv::KeyPoint>& keypoints, cv::Size image_size,
                                 const OrbOptions& o);

// The pyramid levels of `o` an image of `size` has room for (each level at least a pixel).
int UsableOrbLevels(cv::Size size, const OrbOptions& o);

// The features of one image, with a grid over the image for window queries.
class OrbFeatures {
 public:
  // `gray8`: CV_8UC1; `mask`: empty or CV_8UC1, 255 on pixels to avoid (tools).
  // Over UsableOrbLevels of the image, not more.
  static OrbFeatures Extract(const cv::Mat& gray8, const cv::Mat& mask, const OrbOptions& options);
  // From given keypoints and descriptors (one CV_8U row of 32 bytes each), for tests.
  OrbFeatures(std::vector<cv::KeyPoint> keypoints, cv::Mat descriptors, cv::Size image_size);
  OrbFeatures() = default;

  int size() const { return static_cast<int>(keypoints_.size()); }
  const cv::KeyPoint& keypoint(int i) const { return keypoints_[i]; }
  Eigen::Vector2d uv(int i) const { return {keypoints_[i].pt.x, keypoints_[i].pt.y}; }
  // The descriptor of feature i: a 1 x 32 CV_8U row (shares the data).
  cv::Mat descriptor(int i) const { return descriptors_.row(i); }
  const cv::Mat& descriptors() const { return descriptors_; }  // size() x 32 CV_8U
  // Features within `radius` pixels of `uv`.
  std::vector<int> InWindow(const Eigen::Vector2d& uv, double radius) const;

 private:
  void BuildGrid(cv::Size image_size);
  std::vector<cv::KeyPoint> keypoints_;
  cv::Mat descriptors_;
  static constexpr int kCell = 16;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<int>> grid_;
};

int HammingDistance(const cv::Mat& a, const cv::Mat& b);
// The observation among `descriptors` (rows) with the smallest median distance to the others
// (ORB-SLAM's distinctive descriptor of a map point); the only one when there is one.
cv::Mat DistinctiveDescriptor(const std::vector<cv::Mat>& descriptors);

struct OrbMatchOptions {
  int max_distance = 100;  // Hamming distance of a match at most (ORB-SLAM's TH_HIGH), [0, 256]
  double ratio = 0.9;  // best < ratio x second best within the window (ORB-SLAM's tracking), (0, 1]
  bool check_orientation = true;  // drop matches outside the 3 main bins of rotation change
  // Only features within this many pyramid levels of the query's octave (ORB-SLAM: 1), and
  // the window grown by the scale factor to the query's octave; < 0: any level, one window.
  int level_range = 1;
  double scale_factor = 1.2;  // the extractor's, for the window's growth
  bool Check(std::string* why) const;
};

// One point to match: where it should be, its descriptor, and the keypoint angle (degrees)
// and pyramid level it had where last seen (for the orientation and level checks).
struct ProjectionQuery {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  cv::Mat descriptor;
  float angle = -1;
  int octave = -1;  // its pyramid level where last seen (< 0: any level)
};

// For each query, the feature it matched within `radius` pixels (times scale_factor^octave
// when the level check is on), or -1. `taken` (size of the
// features, or empty) marks features already used: they are skipped, and the matched ones are
// marked.
std::vector<int> MatchByProjection(const OrbFeatures& features,
                                   const std::vector<ProjectionQuery>& queries, double radius,
                                   const OrbMatchOptions& options, std::vector<char>* taken);

}  // namespace sdslam
