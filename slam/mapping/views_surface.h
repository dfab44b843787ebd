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
  // Also from planes tilted by this angle (deg) about the reference image's centre, in
  // `refine_tilt_starts` directions evenly spread (0: none): when NRSfM solves too few points
  // for a surface, the fronto-parallel start is the only one, and on a strongly bent surface it
  // can end in the wrong minimum (mandala level 3, docs/mapping.md).
  int refine_tilt_starts = 4;
  double refine_tilt_deg = 15;
  // A tilted start's result is kept only when its reference depths span at most this ratio
  // (95th over 5th percentile): on a strongly tilted view with little motion between the
  // keyframes the edges can also be kept by a degenerate, steeply receding shape.
  double refine_tilt_max_spread = 2.5;
  // ... and only when its final edge RMS is below (1 - this) times the untilted starts' best
  // (mandala seeds: the gains that fixed a wrong minimum were 3-15 %, the ones that moved a
  // right shape along a soft valley 0.7-3 %).
  double refine_tilt_min_gain = 0.04;
  IsometricRefineOptions iso;
};

struct ViewsSurface {
  ViewsNrsfm nrsfm;                 // the infinitesimal-planarity step (warps, normals)
  bool refined = false;             // the surface comes from the refined depths
  bool refined_from_nrsfm = false;  // ... of the start from the NRSfM surface (else planes)
  double refine_ms = 0;             // every start
  int refine_start = 0;             // which start was kept: 0 planes, 1 NRSfM, 2.. the tilts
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
