// The point-tracking experiment (`sdslam track`): seeds tracks at the ground-truth positions
// of visible tracks, tracks them through the sequence with one of the photometric trackers,
// and scores them against tracks.csv. The homography tracker takes its geometry from the
// ground truth here, so the experiment isolates data association.
#pragma once

#include <functional>
#include <map>
#include <string>

#include "core/metrics/point_tracking.h"
#include "core/status.h"
#include "io/sequence.h"
#include "slam/photometric/options.h"

namespace sdslam {

struct TrackExperimentOptions {
  TrackerOptions tracker;
  int reseed_every =
      0;  // also seed, every K frames, the visible tracks not alive; 0 = seed at frame 0 only
  int max_frames = 0;  // use the first N frames; 0 = all
  bool Check(std::string* why) const;
};

struct TrackExperimentResult {
  PointTrackingMetrics metrics;
  std::string tracks_csv;  // frame,track_id,u,v,status
  int frames = 0;
  long track_calls = 0;             // (frame, track) tracking attempts
  double us_per_track = 0;          // tracking time per attempt (the tracker alone)
  double ms_pyramid_per_frame = 0;  // building the current frame's pyramid
  std::map<std::string, long> statuses;
};

Status RunTrackExperiment(const SequenceReader& sequence, const TrackExperimentOptions& options,
                          TrackExperimentResult* result,
                          const std::function<void(int, int)>& progress = nullptr);

}  // namespace sdslam
