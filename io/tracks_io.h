// groundtruth/tracks.csv: "frame,track_id,u,v,visible,x,y,z" (x,y,z world, metres).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/status.h"

namespace sdslam {

struct TrackRow {
  int frame = 0;
  int track_id = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  bool visible = false;
  Eigen::Vector3d p_in_world = Eigen::Vector3d::Zero();
};

inline const char* kTracksHeader = "frame,track_id,u,v,visible,x,y,z\n";
void AppendTrackRow(std::string* out, const TrackRow& row);
// Reads the file; extra columns after the eight are ignored. Errors name file and line.
Status ReadTracksCsv(const std::string& path, std::vector<TrackRow>* rows);

}  // namespace sdslam
