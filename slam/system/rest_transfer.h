// A new template's rest shape from the template it replaces (MappingOptions::carry_rest,
// docs/system.md). A template made at a keyframe is the surface as it is there: rest shape plus
// that moment's deformation. Taking that snapshot as the new rest bakes the deformation (and the
// estimate's error) into every later template. Where the new mesh lies on the old template, its
// vertices instead take the old rest shape at the same surface point; beyond, the new mesh's
// own shape continues from there (its edge vectors, rigidly aligned to the carried part).
#pragma once

#include <Eigen/Core>

#include "core/mesh.h"
#include "core/rigid3.h"

namespace sdslam {

struct RestTransfer {
  MatrixX3d rest;   // the new rest shape, world frame (the snapshot where nothing was carried)
  int carried = 0;  // vertices that took the old rest shape
};

// `mesh_in_cam`: the new template as built (vertices in the keyframe's camera frame);
// `old_F`, `old_nodes_in_cam`: the replaced template's faces and estimated shape there;
// `old_rest_in_world`: its rest shape. A vertex is carried when the ray through it meets the
// old estimate within `max_depth_gap` (relative) of its own depth. Fewer than `min_carried`:
// nothing is carried.
RestTransfer TransferRest(const TriangleMesh& mesh_in_cam, const Rigid3d& world_from_cam,
                          const MatrixX3i& old_F, const MatrixX3d& old_nodes_in_cam,
                          const MatrixX3d& old_rest_in_world, double max_depth_gap = 0.05,
                          int min_carried = 6);

}  // namespace sdslam
