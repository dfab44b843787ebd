// A run folder (docs/formats.md): frames.csv, points.csv, trajectory.txt.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/status.h"
#include "core/tracking_state.h"
#include "io/tum_io.h"

namespace sdslam {

struct RunFrameRow {
  int frame = 0;
  double timestamp = 0;
  TrackingState state = TrackingState::kNotInitialized;
  bool keyframe = false;
  int n_tracked = 0, n_inliers = 0, n_map_points = 0;
  double ms_total = 0;
};

struct RunPointRow {
  int frame = 0;
  long point_id = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();        // observation, pixels
  Eigen::Vector3d p_in_cam = Eigen::Vector3d::Zero();  // estimate in that frame's camera frame
};

inline const char* kFramesHeader =
    "frame,timestamp,state,keyframe,n_tracked,n_inliers,n_map_points,ms_total\n";
inline const char* kPointsHeader = "frame,point_id,u,v,x,y,z\n";
void AppendFrameRow(std::string* out, const RunFrameRow& r);
void AppendPointRow(std::string* out, const RunPointRow& r);

Status ReadFramesCsv(const std::string& path, std::vector<RunFrameRow>* rows);
Status ReadPointsCsv(const std::string& path, std::vector<RunPointRow>* rows);

// Everything `sdslam evaluate` reads from a run folder.
struct RunData {
  std::string dir;
  std::vector<RunFrameRow> frames;
  std::vector<RunPointRow> points;
  std::vector<StampedPose> trajectory;
};
// frames.csv and points.csv are required; trajectory.txt is optional (empty if absent).
Status ReadRun(const std::string& dir, RunData* run);

}  // namespace sdslam
