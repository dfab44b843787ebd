// Options of the SD-DefSLAM system (paper section III, Fig. 2; DESIGN.md).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "slam/deformation/sft_optimizer.h"
#include "slam/features/keypoints.h"
#include "slam/mapping/isometric_refine.h"
#include "slam/mapping/nrsfm.h"
#include "slam/mapping/shape_from_normals.h"
#include "slam/mapping/spline_warp.h"
#include "slam/mapping/template_builder.h"
#include "slam/photometric/options.h"

namespace sdslam {

// fixed: the original code's rule (a keyframe every `keyframe_every` frames, a new template
// every `template_every`); adaptive: a keyframe when the tracked map points fall below a share
// of those at the last keyframe (or after `max_keyframe_gap` frames), a new template when a
// large share of the tracked points lies outside the template or most of it is unseen.
enum class KeyframePolicy { kFixed, kAdaptive };
const char* KeyframePolicyName(KeyframePolicy p);
bool ParseKeyframePolicy(const std::string& s, KeyframePolicy* p);

struct MappingOptions {
  WarpOptions warp;
  // NRSfM's uncertainty gate is off in the mapping job (`--nrsfm-max-uncertainty` turns it
  // on): with it at the bench's 0.1 the re-made templates of mandala level 4 shift and its
  // scale drift leaves [0.8, 1.25] (0.786; 0.845 without).
  NrsfmOptions nrsfm = [] {
    NrsfmOptions n;
    n.max_uncertainty = std::numeric_limits<double>::infinity();
    return n;
  }();
  ShapeFromNormalsOptions sfn;
  // After NRSfM, every keyframe's depths refined by edge-length preservation and the surface
  // taken through them (slam/mapping/isometric_refine.h). Off by default: the paper's NRSfM
  // normals alone. With `--init nrsfm` on 300-frame mandala (README) the refined start is
  // better at levels 0-1 and worse at 2-3, where the tracked correspondences' errors make it
  // accept a wrong surface that NRSfM alone rejects (a plane start follows).
  bool isometric_refine = false;
  IsometricRefineOptions iso;
  // 14 x 14: mandala level 4's crests (radius ~7 cm) need the finer grid (10 x 10: 167 mm).
  TemplateBuildOptions templ{TemplateKind::kGrid, 14};
  AlignmentOptions align;
  int covisible_keyframes = 4;  // earlier keyframes used for the warps of a keyframe
  int min_shared_points = 20;   // points a keyframe must share with all of them
  double min_solved_fraction = 0.5;  // NRSfM: fewer points solved means the NRSfM failed
  // A new NRSfM surface whose alignment to the map leaves an RMS above this share of the mean
  // depth is rejected: the template is then fitted to the map's own estimate instead.
  double max_alignment_rms = 0.05;
  double map_fit_smoothness = 1e-4;  // smoothness of that fallback surface fit
  // The fallback fit extrapolates: its template covers only the keyframe's points within this
  // many pixels of a point the map has; the others stay tracked and wait (0: no limit).
  double map_fit_reach_px = 40;
  bool map_fit_on_mesh = true;  // the fallback template takes the map's mesh where it reaches
  // The plane start's grid reaches this share of the keypoints' box beyond it on every side,
  // so that the camera's sweep finds template where new points can join (no re-templating).
  double initial_plane_margin = 0.02;
  // The first template: NRSfM over the initial keyframes (a plane when it fails), or directly
  // the original code's fronto-parallel plane at depth 1.
  bool initial_plane = true;
  bool Check(std::string* why) const;
};

struct SystemOptions {
  TrackerOptions frame_tracker;      // step 1, frame to frame: gain-bias, SSIM 0.85
  // Step 1 with the patch warped by the homography of the last estimate (eq. 3 from the
  // previous frame's geometry) instead of the translation-only gain-bias model.
  bool step1_homography = true;
  int step1_homography_levels = 3;  // pyramid levels of that warped step (the warp predicts the shape)
  TrackerOptions local_map_tracker;  // step 2, local map from the reference keyframes: homography
  SftOptions sft;         // step 1's optimisation (from the previous frame)
  // Step 2's optimisation starts from step 1's solution: fewer, tighter rounds.
  std::vector<double> refine_thresholds_px = {4.0, 2.5};
  int refine_iterations = 3;
  int min_refine_found = 10;  // step 2's optimisation runs when it re-found at least this many points
  // When step 1 fails (fewer than min_inliers), step 2 alone brings the frame back only with
  // this many re-found points, each above the frame-to-frame SSIM threshold.
  int rescue_min_points = 20;
  // A frame whose coarse image correlates less than this with the previous one is an abrupt
  // change (a covered lens, a cut): LOST, every track dropped.
  double min_frame_ncc = 0.5;
  KeypointOptions keypoints;
  MappingOptions mapping;
  KeyframePolicy keyframe_policy = KeyframePolicy::kAdaptive;
  int keyframe_every = 5;   // fixed policy
  int template_every = 25;  // fixed policy
  double adaptive_min_tracked = 0.75;  // adaptive: keyframe below this share of the last keyframe's
  int max_keyframe_gap = 10;           // adaptive: keyframe after this many frames at the latest
  double adaptive_outside = 0.3;  // adaptive: new template when this share of tracked points is
                                  // outside the template, or less than this share of its nodes is in view
  int init_keyframes = 5;        // keyframes for the initial NRSfM ...
  int init_keyframe_every = 10;  // ... this many frames apart (NRSfM needs the baseline)
  int covisible_min_gap = 10;    // covisible keyframes of a new template: at least this many frames apart
  // New keypoints join the current template (their ray cast onto the estimated surface) or
  // wait, tracked, for the next template; they join only while fewer than embed_new_below of
  // the template's points are tracked (0: always).
  bool embed_new_points = true;
  int embed_new_below = 200;
  // ... and only onto faces the current frame supports: all three nodes within this many rings
  // of a face holding one of the frame's inlier observations (elsewhere the estimate is stale or
  // extrapolated, and casting onto it bakes that error in); -1: anywhere on the template.
  int join_support_rings = 0;
  int join_widen_below = 100;  // ... one ring more while fewer template points are tracked
  // After this many consecutive LOST frames the map is closed and tracking starts a new one
  // from the current frame (a plane at the lost map's depth, in its frame); 0: stay LOST.
  int reinit_after_lost = 10;
  int max_templates = 0;  // stop making new templates after this many (the first included); 0: no limit
  int max_points = 400;    // tracked points the keyframes top up to
  int min_inliers = 20;    // fewer inliers after the deformable optimisation: LOST
  int min_local_map_search = 1;  // step 2 runs when at least this many map points are untracked
  double local_map_max_px = 8;   // a re-found point further than this from its projection is dropped
  int mask_margin = 6;           // pixels of dilation of the tool mask for tracking
  bool sequential = true;  // mapping in the tracking thread (deterministic) or in its own thread
  bool Check(std::string* why) const;
};

}  // namespace sdslam
