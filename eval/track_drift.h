// Whether the points a run uses are where their surface point is: each point's first reported
// observation (points.csv) is cast onto the true surface of that frame (groundtruth/mesh), which
// gives the material point the track claims to follow; every later observation of the point is
// then compared, in pixels, with where the truth moves that material point (the mesh and the
// camera pose of its frame). A track that slid, jumped to a similar-looking place, or follows
// something else has a growing error there, whatever the reconstruction made of it; the 3D
// errors of docs/metrics.md cannot tell a wrong track that the estimate bent to fit from a
// right one (the depth at a wrong pixel is still the true depth there).
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "core/status.h"
#include "io/run_io.h"
#include "io/sequence.h"

namespace sdslam {

struct TrackDriftFrame {
  int observations = 0;  // later observations of evaluated points in this frame
  double median_px = 0;
  double off_4px_fraction = 0;  // share more than 4 px from their material point
};

struct TrackDriftResult {
  bool available = false;   // the sequence has the mesh (groundtruth/mesh); else nothing below
  long points = 0;          // points whose first observation hit the true surface off tools
  long points_skipped = 0;  // first observation off the surface, on a tool pixel, or behind
  long observations = 0;    // their later observations
  std::optional<double> median_px, p90_px, off_4px_fraction;  // over those observations
  std::map<int, TrackDriftFrame> frames;                      // by frame
};

// The threshold of `off_4px_fraction`, pixels (the `sdslam track` survival threshold).
inline constexpr double kTrackDriftPx = 4.0;

// Errors name the file (a mesh or vertices.bin that does not match, poses.txt without a pose
// per frame). A sequence without groundtruth/mesh/rest.ply gives `available` false.
Status EvaluateTrackDrift(const SequenceReader& sequence, const RunData& run,
                          TrackDriftResult* result);

}  // namespace sdslam
