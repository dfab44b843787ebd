// Relocalisation after a loss (paper III-C): the keyframes' ORB features in a bag-of-words
// place database; a lost frame's features query it for candidate keyframes, are matched to
// the map points those keyframes' features describe (within the same vocabulary node,
// descriptor distance and ratio tests), and give a camera pose by PnP with RANSAC, its inlier
// threshold loosened for deformation. The system then runs the deformable optimisation on the
// candidate's template from that pose (slam/system).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/rigid3.h"
#include "slam/features/orb_matcher.h"
#include "slam/features/place_database.h"
#include "slam/features/vocabulary.h"

namespace sdslam {

struct RelocalisationOptions {
  bool enabled = true;
  // The vocabulary file (docs/formats.md); empty: the one shipped in assets/vocabulary/.
  std::string vocabulary;
  OrbOptions orb;                // the extractor of keyframes and lost frames (DefSLAM's settings)
  int max_candidates = 5;        // keyframes tried per lost frame, best score first, >= 1
  double min_score_ratio = 0.5;  // ... those scoring at least this share of the best, [0, 1]
  // A keyframe's ORB feature describes the map point tracked there within this many pixels
  // (times the scale factor to the feature's level); the DefSLAM mode links its own matches.
  double link_px = 3;
  int max_distance = 50;         // Hamming distance of a relocalisation match (ORB-SLAM's TH_LOW)
  double ratio = 0.75;           // best below this share of the second best in the same node
  int vocabulary_levels_up = 2;  // matches only within the vocabulary node this far above the words
  int min_matches = 15;          // a candidate needs this many matches to its map points ...
  double pnp_threshold_px = 6;   // ... PnP inliers within this many pixels (rigid: ~2.5) ...
  int pnp_iterations = 300;
  int min_pnp_inliers = 12;  // ... at least this many ...
  int min_inliers = 30;      // ... and the deformable optimisation after it keeps this many
  // Maps closed after a loss (a new map started) are kept, at most this many (the newest), and
  // a lost frame the current map cannot relocalise is tried against them, newest first; on
  // success that map goes on and the current one is kept in its place. 0: closed maps are
  // dropped (the behaviour before, and always in the DefSLAM mode: the original keeps one map).
  int earlier_maps = 8;
  bool Check(std::string* why) const;
};

// A keyframe in the database: its features that describe map points.
struct PlaceKeyframe {
  int keyframe = 0;
  cv::Mat descriptors;       // linked features, CV_8U rows
  std::vector<long> points;  // their map point indices
  FeatureVector fv;          // over the linked features (indices into `descriptors`)
};

// A candidate keyframe for a lost frame, and the frame's features matched to its points.
struct RelocalisationCandidate {
  int keyframe = 0;
  double score = 0;
  std::vector<std::pair<long, int>> matches;  // (map point index, frame feature)
};

class Relocaliser {
 public:
  Relocaliser(std::shared_ptr<const Vocabulary> vocabulary, const RelocalisationOptions& options);
  // `point_of_feature[i]`: the map point feature i describes, or -1. The place is described by
  // all features; only the linked ones are kept for matching.
  void AddKeyframe(int keyframe, const OrbFeatures& features,
                   const std::vector<long>& point_of_feature);
  void Clear();
  int size() const { return static_cast<int>(keyframes_.size()); }
  // Candidates for a frame's features, best first, with their matches.
  std::vector<RelocalisationCandidate> Candidates(const OrbFeatures& frame) const;
  const Vocabulary& vocabulary() const { return *vocabulary_; }

 private:
  std::shared_ptr<const Vocabulary> vocabulary_;
  RelocalisationOptions o_;
  PlaceDatabase db_;
  std::vector<PlaceKeyframe> keyframes_;  // by database entry
};

// For the SD mode's keyframes: each feature linked to the closest point within link_px (times
// scale_factor^octave) of it, each point to one feature at most; -1 where none.
std::vector<long> LinkFeaturesToPoints(const OrbFeatures& features,
                                       const std::vector<std::pair<long, Eigen::Vector2d>>& points,
                                       double link_px, double scale_factor);

struct PnpResult {
  bool ok = false;
  Rigid3d cam_from_world;
  std::vector<int> inliers;  // indices into the correspondences
};
// The camera pose from world points and their normalised image coordinates (x/z, y/z), with
// RANSAC (OpenCV's solvePnPRansac, EPnP minimal sets, refined on the inliers); `threshold`
// in normalised units.
PnpResult SolvePnpRansac(const std::vector<Eigen::Vector3d>& world,
                         const std::vector<Eigen::Vector2d>& normalized, double threshold,
                         int iterations, int min_inliers);

}  // namespace sdslam
