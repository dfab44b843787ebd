// The self-contained job a keyframe hands the mapping stage (slam/system/mapper.h): its
// points' normalised coordinates, the map's estimate of them and of the template in the
// keyframe's camera frame, and the covisible keyframes' observations of the same points.
#pragma once

#include "core/camera.h"
#include "slam/system/deformable_map.h"
#include "slam/system/mapper.h"

namespace sdslam {

// What the job needs beyond the map.
struct MappingJobContext {
  Camera camera;
  int generation = 0;              // the map's number (a re-initialisation starts a new one)
  double plane_depth = 1;          // the plane start's depth
  int covisible_keyframes = 4;     // up to twice this many covisible keyframes are offered
  int covisible_min_gap = 10;      // ... at least this many frames apart
  int window_keyframes = 0;        // the window adjustment's keyframes (0: none)
  int window_first_keyframes = 0;  // ... only at each template's first this many (0: always)
  double map_inlier_fraction = 0;  // MappingJob::map_inlier_fraction
};

// The job of keyframe `kf_index`; `initial`: the first template (no map to align to; the
// covisible keyframes are the later ones).
MappingJob MakeMappingJob(const DeformableMap& map, int kf_index, bool initial,
                          const MappingJobContext& context);

}  // namespace sdslam
