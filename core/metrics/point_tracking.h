// Point-tracking metrics against ground-truth tracks (docs/metrics.md): position
// accuracy within 0.5..8 px, median end-point error, survival, false-track rate.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace sdslam {

// One seeded track of a tracker run: the ground-truth track it follows, the frame it was
// seeded in, the frame its window ends (exclusive: the next reseed of that track, or the
// sequence end), and what the tracker reported in each frame after the seed.
struct TrackInstance {
  int track_id = 0;
  int seed_frame = 0;
  int end_frame = 0;
  // reported[f - seed_frame - 1] for frames seed_frame+1 .. end_frame-1; a frame after the
  // tracker dropped the track is not reported.
  std::vector<bool> reported;
  std::vector<Eigen::Vector2d> uv;
};

// Ground truth lookup: visible and uv of track `id` at `frame`.
struct GroundTruthTracks {
  int num_frames = 0, num_tracks = 0;
  std::vector<unsigned char> visible;  // frame-major, num_frames x num_tracks
  std::vector<Eigen::Vector2d> uv;
  bool Visible(int frame, int id) const {
    return visible[static_cast<size_t>(frame) * num_tracks + id] != 0;
  }
  const Eigen::Vector2d& Uv(int frame, int id) const {
    return uv[static_cast<size_t>(frame) * num_tracks + id];
  }
};

struct PointTrackingMetrics {
  static constexpr double kThresholds[5] = {0.5, 1, 2, 4, 8};
  double pts_within[5] = {0, 0, 0, 0,
                          0};  // fraction of ground-truth-visible (frame, track) pairs within d px
  double pts_within_avg = 0;
  double median_error_px = 0;  // over pairs both call visible
  double survival =
      0;  // mean fraction of a track's visible life before it fails (error > 4 px or dropped)
  double false_track_rate =
      0;  // reported pairs the ground truth calls not visible / reported pairs
  long visible_pairs = 0, reported_pairs = 0, both_pairs = 0;
  int instances = 0;
};

PointTrackingMetrics ScorePointTracks(const std::vector<TrackInstance>& instances,
                                      const GroundTruthTracks& gt,
                                      double survival_threshold_px = 4.0);

}  // namespace sdslam
