// The run folder's files beyond FORMATS.md that say what the tracking saw, for `sdslam report`
// (docs/formats.md): associations.csv (every map point found in each frame, by which step,
// kept or rejected) and map/nodes.bin with its index map/nodes.csv (the active template's
// nodes at every tracked frame's estimate, in that frame's camera frame).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/mesh.h"
#include "core/status.h"

namespace sdslam {

struct RunAssociationRow {
  int frame = 0;
  long point_id = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  int step = 1;  // 1: frame to frame; 2: the local-map search
  bool inlier = false;
};

inline const char* kAssociationsHeader = "frame,point_id,u,v,step,inlier\n";
void AppendAssociationRow(std::string* out, const RunAssociationRow& r);
Status ReadAssociationsCsv(const std::string& path, std::vector<RunAssociationRow>* rows);

// One tracked frame's template estimate: map/template_NNN_rest.ply (NNN = template_number)
// gives the faces, `nodes` its vertices in the frame's camera frame (the system's scale).
struct RunFrameNodes {
  int frame = 0;
  int template_number = 0;
  MatrixX3d nodes;
};

inline const char* kNodesIndexHeader = "frame,template,offset,vertices\n";
// map/nodes.bin (little-endian float32, each frame's #V x 3 after the previous one's) and its
// index map/nodes.csv (`offset` counts vertices from the file's start).
void FormatNodes(const std::vector<RunFrameNodes>& frames, std::string* bin, std::string* index);
// Reads both; every index row is checked against the file (offsets within it, in order, no
// overlap) and every coordinate must be finite. Errors name the file and the row.
Status ReadNodes(const std::string& bin_path, const std::string& index_path,
                 std::vector<RunFrameNodes>* frames);

}  // namespace sdslam
