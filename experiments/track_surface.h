// The ground-truth surface under the tracks of a sequence: the deformed mesh of every frame,
// the poses, and the face of the rest mesh that holds each track (found once at frame 0).
#pragma once

#include <vector>

#include "core/status.h"
#include "io/sequence.h"

namespace sdslam {

struct TrackSurface {
  MatrixX3i F;
  std::vector<MatrixX3d> vertices;  // per frame, world
  std::vector<int> face_of_track;   // -1 when not found
  std::vector<StampedPose> poses;
  // The unit normal of the track's face at `frame` in that frame's camera, facing the camera;
  // false when the track has no face.
  bool NormalInCamera(int track, int frame, Eigen::Vector3d* n) const;
};

Status LoadTrackSurface(const SequenceReader& seq, const std::vector<TrackRow>& rows,
                        int num_tracks, TrackSurface* s);

}  // namespace sdslam
