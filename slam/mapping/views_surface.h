// A keyframe's surface from its correspondences with covisible keyframes: warps and
// infinitesimal-planarity NRSfM (nrsfm.h), optionally the isometric refinement of every
// keyframe's depths (isometric_refine.h), then a smooth depth surface over the reference image
// (shape_from_normals.h): from the NRSfM normals, or through the refined depths. One function
// for the mapping job and the `sdslam nrsfm` bench, so that both measure the same thing.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slam/mapping/isometric_refine.h"
#include "slam/mapping/nrsfm.h"
#include "slam/mapping/shape_from_normals.h"

namespace sdslam {

struct ViewsSurfaceOptions {
  WarpOptions warp;
  NrsfmOptions nrsfm;
  ShapeFromNormalsOptions sfn;
  bool refine = true;  // the isometric refinement after NRSfM
  // The refinement has local minima: it runs from fronto-parallel planes and, when NRSfM gave
  // a surface, from that surface too, and keeps the start whose edges agree best (the lower
  // final RMS); either start alone fails on some mandala level-3 keyframe sets
  // (docs/mapping.md).
  bool refine_from_nrsfm = true;
  IsometricRefineOptions iso;
};

struct ViewsSurface {
  ViewsNrsfm nrsfm;                 // the infinitesimal-planarity step (warps, normals)
  bool refined = false;             // the surface comes from the refined depths
  bool refined_from_nrsfm = false;  // ... of the start from the NRSfM surface (else planes)
  double refine_ms = 0;             // both starts
  IsometricRefineSummary iso;       // when the refinement ran
  std::vector<bool> point_ok;       // per reference point: the surface is built from it
  int used_points = 0;              // how many
  DepthSurface surface;             // relative depth over the reference image
  std::string message;              // why it failed
};

// `x0`: the reference keyframe's points, `views[j]`: the same points in covisible keyframe j
// (normalised coordinates); `fx` converts the warps' pixel thresholds. The refinement does not
// need NRSfM's normals, only its warps: it runs whenever they were fitted and the views differ.
// The refinement reads the other views' points through the warps (their noise smoothed).
bool SurfaceFromViews(const std::vector<Eigen::Vector2d>& x0,
                      const std::vector<std::vector<Eigen::Vector2d>>& views, double fx,
                      const ViewsSurfaceOptions& options, ViewsSurface* out);

}  // namespace sdslam
