// Windowed deformable bundle adjustment (what NR-SLAM's mapping does and DefSLAM lacks): the
// last keyframes' poses and deformed shapes and the template's rest shape, solved jointly from
// the points' tracked observations. The energy is the deformable tracking's (eq. 4) summed over
// the window's keyframes, with the rest shape free instead of fixed: per keyframe the robust
// reprojection of its observations, the stretching of every edge and the change of every
// interior node's Laplacian between that keyframe's shape and the rest shape, and the pull of
// its nodes toward rest. A template made from one view (the fronto-parallel plane start, or a
// map fit of the current estimate) carries that view's error in its rest shape; the tracking of
// single frames cannot remove it, since every frame is explained against that rest shape. Seen
// from several keyframes with parallax, the rest shape the images agree on is found.
//
// Gauge: the oldest keyframe's pose is held fixed (the world frame) and the rest shape's total
// edge length is held at its value (the map's scale), so the window's solution stays in the
// map's frame and scale. (Holding one node's depth instead keeps the normal equations sparser
// and the solve faster, but was worse on 17 of 19 mandala runs compared: docs/mapping.md.)
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/rigid3.h"
#include "slam/deformation/template.h"

namespace sdslam {

struct WindowBaOptions {
  bool enabled = true;
  int keyframes = 5;      // the window: this many most recent keyframes of the template, >= 2
  int min_points = 30;    // points observed in at least two of them, or no adjustment
  int iterations = 10;    // Levenberg-Marquardt iterations
  double huber_px = 2.0;  // robust threshold of the reprojection, pixels
  // Term weights, each normalised by its count per keyframe as the tracking's (SftOptions):
  // reprojection per observation (pixels^2), relative stretching per edge, Laplacian change
  // per interior node (over the mean edge), displacement from rest per node (over the mean edge).
  double reprojection_weight = 1.0;
  double stretch_weight = 2e4;
  double bending_weight = 20;
  double rest_weight = 3.0;
  // The rest shape's change by the adjustment, per node (over the mean edge): a damping that
  // lets the rest shape follow what the images agree on over successive windows, not jump to
  // what one window's ill-conditioned shapes allow.
  double rest_prior_weight = 0.0;
  // The scale anchor: (total rest edge length / its value - 1)^2 times this.
  double scale_weight = 1e6;
  // The result is refused when the reprojection RMS of the observations after the adjustment
  // exceeds this factor of the one before (a diverged solve).
  double max_rms_ratio = 1.05;
  // Not adjusted when the observations disagree with the tracked estimate by more than this
  // RMS before the adjustment, pixels: the window's tracks or its template are then not what
  // the adjustment assumes (inlier tracks of one surface), and on mandala level 4 adjusting
  // such windows made the error grow (docs/mapping.md).
  double max_rms_px_before = 1.0;
  // Adjusted only at the first this many keyframes of each template (the keyframe that made it
  // counts as the first; 0: at every keyframe). What the window corrects is the template's start
  // (a plane start's tilt, a map fit's inherited error); later, at levels 0-3, it moved rest
  // shapes the tracking had right (docs/results.md, "Tracks that last with the window").
  int first_keyframes = 0;
  // Adjusted only while the active template is a plane start (the fronto-parallel plane of the
  // first map, or of a map after a loss). An NRSfM start already has its shape from several
  // views; on mandala levels 0-2 the window made every such start worse, and helped where the
  // plane was kept (docs/results.md, "Tracks that last with the window adjustment").
  bool plane_only = false;
  bool Check(std::string* why) const;
};

// One keyframe of the window: its pose and deformed nodes (world frame) as tracked, and its
// observations of the embedded points (`points` indexes the points passed to RefineWindow).
struct WindowBaView {
  Rigid3d cam_from_world;
  MatrixX3d nodes;
  std::vector<int> points;
  std::vector<Eigen::Vector2d> uv;
};

struct WindowBaResult {
  bool ok = false;
  std::string message;                  // why it was not adjusted
  MatrixX3d rest;                       // the rest shape (world frame)
  std::vector<Rigid3d> cam_from_world;  // per view
  std::vector<MatrixX3d> nodes;         // per view
  int points = 0;                       // observed in >= 2 views
  int observations = 0;
  double rms_px_before = 0, rms_px_after = 0;  // over the observations used
  double ms = 0;
};

// Adjusts the window `views` (oldest first) of template `tmpl` with the points embedded as
// `points`. Only points observed in at least two views take part.
WindowBaResult RefineWindow(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                            const std::vector<WindowBaView>& views, const Camera& camera,
                            const WindowBaOptions& options);

}  // namespace sdslam
