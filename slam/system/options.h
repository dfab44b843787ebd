// Options of the SD-DefSLAM system (paper section III, Fig. 2; docs/system.md).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "slam/deformation/sft_optimizer.h"
#include "slam/deformation/window_ba.h"
#include "slam/features/keypoints.h"
#include "slam/features/orb_matcher.h"
#include "slam/mapping/isometric_refine.h"
#include "slam/mapping/nrsfm.h"
#include "slam/mapping/shape_from_normals.h"
#include "slam/mapping/spline_warp.h"
#include "slam/mapping/template_builder.h"
#include "slam/photometric/options.h"
#include "slam/relocalization/relocaliser.h"
#include "slam/system/keyframe_policy.h"

namespace sdslam {

struct MappingOptions {
  WarpOptions warp;
  // NRSfM's uncertainty gate is off in the mapping job (`--nrsfm-max-uncertainty` turns it
  // on): at the bench's 0.1 it moved mandala level 4's scale drift out of [0.8, 1.25]
  // (docs/system.md).
  NrsfmOptions nrsfm = [] {
    NrsfmOptions n;
    n.max_uncertainty = std::numeric_limits<double>::infinity();
    return n;
  }();
  ShapeFromNormalsOptions sfn;
  // After NRSfM, every keyframe's depths refined by edge-length preservation and the surface
  // taken through them (slam/mapping/isometric_refine.h). Off by default: the paper's NRSfM
  // normals alone: on tracked correspondences it can accept a wrong surface that NRSfM alone
  // rejects (docs/results.md).
  bool isometric_refine = false;
  // The refinement for the first template's NRSfM only (the NRSfM start), whatever
  // isometric_refine says for the later ones (the plane start's rival: InitOptions).
  bool isometric_refine_initial = false;
  IsometricRefineOptions iso;
  // 14 x 14: mandala level 4's crests (radius ~7 cm) need the finer grid (docs/system.md).
  TemplateBuildOptions templ{TemplateKind::kGrid, 14};
  AlignmentOptions align;
  int covisible_keyframes = 4;       // earlier keyframes used for the warps of a keyframe
  int min_shared_points = 20;        // points a keyframe must share with all of them
  double min_solved_fraction = 0.5;  // NRSfM: fewer points solved means the NRSfM failed
  // A new NRSfM surface whose alignment to the map leaves an RMS above this share of the mean
  // depth is rejected: the template is then fitted to the map's own estimate instead.
  double max_alignment_rms = 0.05;
  // ... or whose best-fit plane is tilted against the map's by more than this (deg; 0: no
  // limit), or that agrees (within the alignment's gate) with less than this share of the
  // map's points: the alignment's RMS is over its inliers only.
  double max_template_tilt_deg = 0;
  double min_alignment_inliers = 0;
  double map_fit_smoothness = 1e-4;  // smoothness of that fallback surface fit
  // A later template (not the first) is tried by NRSfM only while the map explains less than
  // this share of its local map's points (MappingJob::map_inlier_fraction); above it the map's
  // own estimate continues (map-fit): NRSfM's surface (1-2 % of depth off at best) replaced
  // maps tracked to a fraction of that on every run measured (docs/system.md). 1: always.
  double nrsfm_below_map_inliers = 0.8;
  // The fallback fit extrapolates: its template covers only the keyframe's points within this
  // many pixels of a point the map has; the others stay tracked and wait (0: no limit). 80
  // since session 40 (was 40: a camera walking onto new tissue outran the map and was lost;
  // docs/relocalisation.md "Why the exploration makes new maps").
  double map_fit_reach_px = 80;
  // Templates that keep what the replaced one knew (`sdslam run --lasting-tracks`,
  // docs/system.md). carry_rest: a later template keeps the replaced one's rest shape where
  // they overlap (slam/system/rest_transfer.h) instead of taking the keyframe's estimate as
  // its rest; then the patches' reference triangles stand for the carried rest
  // (tri_ref_from_estimate false) or for the keyframe's estimate (true, as without it).
  bool carry_rest = false;
  bool tri_ref_from_estimate = true;
  // A new template's tracked points take their patches anew from the frame it is applied in
  // (false: they keep the patches they were found by).
  bool reanchor_new_template = true;
  // A new template also takes the replaced one's points its keyframe does not see (the local
  // map step 2 searches), where their estimate lies on the new mesh; false: they leave the map.
  bool carry_untracked = false;
  // A later template fitted to the map after NRSfM failed on a map that explains less than
  // nrsfm_below_map_inliers of its local map (a copy of an estimate the images disagree with,
  // its errors included) replaces the current template only when that one is leaving the view
  // (KeyframeOptions::out_of_view); otherwise the current template goes on. Map fits of a map
  // that explains what the camera sees are applied as before. SD mode only.
  bool map_fit_only_when_needed = true;
  // ... the gate lifted while more than this share of the tracked points lie off the current
  // template's estimated surface (their rays miss it: the camera over ground the template does
  // not cover, where a template fitted to the map is what the map needs); 0: never lifted.
  double map_fit_lift_outside_above = 0.4;
  // A new template takes new points (not in the replaced one) only where the replaced
  // template's estimate does not reach; false: wherever its mesh covers them.
  bool join_outside_old = false;
  bool map_fit_on_mesh = true;  // the fallback template takes the map's mesh where it reaches
  // The plane start's grid reaches this share of the keypoints' box beyond it on every side,
  // so that the camera's sweep finds template where new points can join (no re-templating).
  double initial_plane_margin = 0.02;
  // The first template: NRSfM over the initial keyframes (a plane when it fails), or directly
  // the original code's fronto-parallel plane at depth 1.
  bool initial_plane = true;
  // At every keyframe, the windowed deformable bundle adjustment of the active template's rest
  // shape with the last keyframes' poses and shapes (slam/deformation/window_ba.h), applied to
  // the map before the frame after it is tracked. Off by default until the tables of
  // docs/results.md are regenerated with it (docs/results.md, accuracy over seeds).
  WindowBaOptions window = [] {
    WindowBaOptions w;
    w.enabled = false;
    return w;
  }();
  bool Check(std::string* why) const;
};

// Step 1 of every frame (paper III-A): the map points' patches tracked from the previous frame.
struct FrameToFrameOptions {
  TrackerOptions tracker;  // gain-bias (eq. 2), SSIM 0.85
  // The patch warped by the homography of the last estimate (eq. 3 from the previous frame's
  // geometry) instead of the translation-only gain-bias model.
  bool homography = true;
  int homography_levels =
      3;  // pyramid levels of that warped step, >= 1 (the warp predicts the shape)
  // The rigid rescue (mode sd): when the optimisation from the last pose keeps less than
  // `rescue_below` of step 1's observations (or fails), the camera pose is found by PnP with
  // RANSAC on the observed points' positions in the last estimate (rescue_px, OpenCV's
  // solvePnPRansac) and the optimisation runs again from it; the solution with more inliers is
  // kept. A camera that moved far between two frames otherwise leaves the optimisation in a
  // wrong minimum with most of its correct tracks rejected. 0: off. With a new map after 5
  // lost frames (LossOptions::reinit_after) it meets the relocalisation bounds on every
  // exploration run, at some scale drift (docs/system.md).
  double rescue_below = 0.5;
  double rescue_px = 4;
  int rescue_min_observations = 20;  // fewer step-1 observations: no rescue
  // The flow prior: every tracked point first tracked from the previous image into this one
  // (OpenCV's pyramidal LK, forward and backward; a point whose round trip misses by more than
  // `prior_fb_px` is not tracked in step 1), then the warped reference patch (eq. 3) started
  // there on `prior_levels` levels and kept only within `prior_gate_px` of it; where the patch
  // fails, the point is dropped, or with `prior_fallback` takes the flow's position. On by
  // default since session 33 (with keep_rejected 30, no step-2 optimisation after a good step 1
  // and the banded solver: docs/results.md "Accuracy over seeds"); the paper's step 1 starts
  // from the last position (flow_prior false, prior_fallback false, keep_rejected 0).
  bool flow_prior = true;
  int prior_levels = 1;
  double prior_gate_px = 1.5;
  double prior_fb_px = 1.0;
  bool prior_fallback = true;
  // A point the optimisation rejects is followed on from its image position for up to this
  // many frames (an observation again in each, kept once the rounds accept it); 0: dropped.
  int keep_rejected = 30;
  // Those points stay out of the frame's optimisations and rejoin (tracked, an observation
  // from the next frame on) when the frame's estimate projects them within step 2's last
  // round's threshold; false: they are observations again at once (the optimisation's
  // rounds keep or reject them; about twice the optimisation's time at level 4).
  bool rejoin_by_residual = false;
  // Threads that track the points (each point's patch is tracked on its own, so any count
  // gives the same tracks to the bit); >= 1.
  int threads = 2;
  bool Check(std::string* why) const;
};

// Step 2 (paper III-A, docs/system.md): the template's points not tracked in step 1, projected with
// step 1's estimate and re-found from their reference keyframes, then the optimisation again.
struct LocalMapOptions {
  bool enabled = true;  // false: no point is re-found (the local map is only counted; ablation)
  // Homography LK (eq. 3) on one pyramid level, a few iterations, seeded at the projection,
  // with the local-map SSIM threshold (0.75).
  TrackerOptions tracker = [] {
    TrackerOptions t;
    t.model = TrackerModel::kHomography;
    t.lk.levels = 1;
    t.lk.iterations = 6;
    t.ssim.threshold = t.ssim.local_map_threshold;
    return t;
  }();
  double max_px = 8;  // a re-found point further than this from its projection is dropped, > 0
  // Step 2's optimisation starts from step 1's solution: fewer, tighter rounds.
  std::vector<double> refine_thresholds_px = {4.0, 2.5};
  int refine_iterations = 3;  // per round, >= 1
  // Mode sd: after a step 1 that kept its frame, the optimisation runs again with the re-found
  // points (the paper's step 2) only with `refine`; false (the default since session 33): they
  // join unjudged, as observations of the next frame, whose step-1 rounds keep or reject them
  // (with the flow prior at level 4: the frame 25.3 against 35.4 ms, 22.07 against 22.51 mm
  // median over 16 seeds; docs/results.md, session 32). When step 1
  // failed, step 2's optimisation always runs (the rescue). Mode defslam always runs it
  // (DefSLAM's TrackLocalMap optimises again).
  bool refine = false;
  int min_refine_found =
      10;  // with refine: the optimisation runs when at least this many were re-found
  // When step 1 fails (fewer than min_inliers), step 2 alone brings the frame back only with
  // this many re-found points, each above the frame-to-frame SSIM threshold.
  int rescue_min_points = 20;
  // Mode sd: such a frame takes its pose from the optimisation and keeps the last tracked
  // frame's shape (the template's nodes as they were), instead of the shape the few re-found
  // points give. Off by default (docs/relocalisation.md; measured against no pull, weight 0):
  // on the pulled-out exploration it met the last relocalisation bound (1.60x -> 1.44x), but
  // where step 2 alone carries the tracking for long (a 120-frame exploration at 320x240: 57
  // such frames of 120) the frozen shape loses frames (78 against 86 tracked), and the scale
  // drift is higher on all six exploration runs. Mode defslam always takes the optimisation's
  // shape.
  bool rescue_keeps_shape = false;
  // Mode sd: such a frame's optimisation also pulls each free node toward the last tracked
  // frame's shape (SftOptions::start_weight, (displacement / mean edge)^2): the shape held near
  // the last one without being frozen; 0: off (the default before session 35). With it the
  // exploration meets the relocalisation bounds on 9 of 10 runs (seeds 1-5, lens covered and
  // pulled out) against 7 (docs/relocalisation.md); no mandala, organ or heart run of the
  // sweeps has such a frame.
  double rescue_shape_weight = 1000;
  int threads = 2;  // threads that re-find the points (the same points found with any count), >= 1
  bool Check(std::string* why) const;
};

// The first template (docs/system.md): see MappingOptions::initial_plane.
struct InitOptions {
  int keyframes = 5;  // keyframes for the initial NRSfM, >= 3 ...
  // ... this many frames apart, >= 1: NRSfM needs the baseline, and the rival (below) is
  // compared at frame (keyframes - 1) x this (20; at 10 apart, frame 40: worse on mandala
  // levels 1-2, docs/system.md)
  int keyframe_every = 5;
  // With the NRSfM start, also a plane over the same first keyframe, both replayed over the
  // buffered frames; the one whose replay costs less is kept.
  bool choose = false;
  // The NRSfM start's replay cost is weighed up by (1 + this x its non-planarity: RMS off its
  // best-fit plane over depth) before the comparison.
  double choose_bend_penalty = 10;
  // With the plane start (MappingOptions::initial_plane): the plane tracks from the first
  // frame while the same comparison runs beside it, over the first keyframe's tracks of the
  // next (keyframes - 1) x keyframe_every frames; when the NRSfM start wins there, its
  // template (replayed to the current frame) replaces the plane's (docs/system.md). The SD
  // mode's: the DefSLAM baseline keeps the original code's plane.
  bool rival = true;
  // ... and only when its weighed cost is below this x the plane's (in (0, 1]): a start that
  // explains the first frames only a little better than the plane is not worth the switch.
  double rival_margin = 0.875;
  // The rival's NRSfM with the isometric refinement (MappingOptions::isometric_refine_initial
  // for it alone): the replay decides whether it is kept, which the NRSfM start lacks.
  bool rival_refine = true;
  // With the rival: the plane itself turned as well (the default since session 37). The
  // fronto-parallel plane is wrong by the surface's tilt against the first camera (1-4 deg on
  // the mandala, constant from frame 0); tilted planes are replayed over the same frames,
  // searched by a compass search over the normal's angles about the camera's x and y axes
  // (steps from `plane_tilt_step_deg`, halved down to `plane_tilt_min_step_deg`, within
  // `plane_tilt_max_deg` of fronto-parallel, two trials at a time), and the best one, replayed
  // over all the frames, replaces the fronto-parallel plane when its replay succeeded on as
  // many frames and cost below `plane_tilt_margin` x the plane's. SD mode, the first map only.
  bool plane_tilt_search = true;
  double plane_tilt_step_deg = 4;
  double plane_tilt_min_step_deg = 0.25;
  double plane_tilt_max_deg = 20;
  double plane_tilt_margin = 0.98;
  // ... each tilted plane replayed over every this-many-th buffered frame only (1: all of them;
  // else the fronto-parallel plane's replay over the same frames is run too, to compare with).
  int plane_tilt_replay_every = 5;
  // ... run only when the fronto-parallel plane's replay moved the camera by at least this
  // share of the plane's depth (without parallax the replay cannot tell a tilt; the heart's
  // almost still endoscope moves 0.02-0.03 in its first 20 frames, the mandala's 0.08-0.12).
  double plane_tilt_min_baseline = 0.05;
  // ... and a turned plane replaces an NRSfM start that beat the fronto-parallel plane only
  // when that NRSfM surface is itself nearly a plane (non-planarity, as choose_bend_penalty
  // weighs it, at most this: the mandala print's NRSfM starts 0.0006-0.0023 at levels 0-1,
  // 0.0024-0.0055 at level 2, 0.004-0.018 at level 3; the organ's 0.0049-0.0115, the heart's
  // and the exploration's 0.009-0.028), and then by the same comparison (rival_margin); a
  // curved NRSfM surface is kept. 0.006 since session 41 (was 0.004): the search then also
  // reaches the mandala's level-2/3 starts of 0.004-0.006, which the replay mostly hands to the
  // turned plane (docs/results.md).
  double plane_tilt_nrsfm_max_bend = 0.006;
  bool Check(std::string* why) const;
};

// How new keypoints join the current template (their ray cast onto the estimated surface) or
// wait, tracked, for the next template.
struct JoinOptions {
  bool embed_new_points = true;  // false: every new point waits for the next template
  int embed_new_below =
      200;  // join only while fewer than this many template points are tracked (0: always)
  // ... and only onto faces the current frame supports: all three nodes within this many rings
  // of a face holding one of the frame's inlier observations (elsewhere the estimate is stale or
  // extrapolated, and casting onto it bakes that error in); -1: anywhere on the template.
  int support_rings = 0;
  int widen_below = 100;  // ... one ring more while fewer template points are tracked, >= 0
  // ... and only while the map explains at least this share of its local map (the mean
  // inlier_fraction over the last tracked frames): the estimate they are cast onto is then
  // trusted. 0: no such gate; [0, 1]. SD mode only.
  double min_map_inliers = 0.8;
  // ... that gate lifted while more than this share of the tracked points lie off the
  // template's estimated surface (MappingOptions::map_fit_lift_outside_above); 0: never.
  double lift_outside_above = 0.4;
  bool Check(std::string* why) const;
};

// Losing track, and what follows.
struct LossOptions {
  int min_inliers = 20;  // fewer inliers after the deformable optimisation: LOST, >= 6
  // A frame whose coarse image correlates less than this with the previous one is an abrupt
  // change (a covered lens, a cut): LOST, every track dropped. [-1, 1]
  double min_frame_ncc = 0.5;
  // After this many consecutive LOST frames the map is closed and tracking starts a new one
  // from the current frame (a plane at the lost map's depth, in its frame); 0: stay LOST.
  // With relocalisation, only frames it failed on count, and only those with at least
  // `reinit_min_features` ORB features (a covered lens has nothing to start a map from, and
  // waiting keeps the old map for when the view comes back). Mode sd; the DefSLAM baseline
  // uses DefslamOptions::reinit_after.
  int reinit_after = 5;
  int reinit_min_features = 100;
  bool Check(std::string* why) const;
};

// The data association of tracked frames: sd, the paper's photometric tracking (steps 1 and
// 2 above); defslam, the original DefSLAM's ORB features matched by projection (below),
// everything else the same (template, deformable optimisation, mapping, loss).
enum class TrackingMode { kSd, kDefslam };
const char* TrackingModeName(TrackingMode m);
bool ParseTrackingMode(const std::string& s, TrackingMode* m);

// The DefSLAM baseline (docs/system.md): ORB features in every frame (masked); step 1 matches
// the points tracked in the last frame, projected with the last estimate, in a window of
// `window_px` (`wide_window_px` when fewer than `widen_below` matched: DefSLAM's motion-model
// search); step 2 matches the template's other points in view, projected with step 1's
// estimate, in `local_window_px` (its local-map search). New points at keyframes are ORB
// features; a point's descriptor is the most distinctive of those it had at its keyframes.
struct DefslamOptions {
  OrbOptions orb;
  OrbMatchOptions match;  // step 1: ratio 0.9, orientation check
  // Step 1 predicts with the constant-velocity motion model (the last pose moved by the last
  // frame-to-frame motion, ORB-SLAM's TrackWithMotionModel); false: the last pose, as
  // DefSLAM's TrackWithMotionModel does (docs/experiments.md).
  bool motion_model = true;
  double window_px = 20;
  double wide_window_px = 25;
  int widen_below = 20;
  double local_window_px = 4;
  OrbMatchOptions local_match = [] {  // step 2: ratio 0.8 (ORB-SLAM's local-map search)
    OrbMatchOptions m;
    m.ratio = 0.8;
    m.check_orientation = false;
    return m;
  }();
  int max_descriptors = 8;  // keyframe observations kept per point, >= 1
  // DefSLAM's code: a keyframe every 10 frames, each with a new template.
  KeyframeOptions keyframes = [] {
    KeyframeOptions k;
    k.policy = KeyframePolicy::kFixed;
    k.every = 10;
    k.template_every = 10;
    return k;
  }();
  // The baseline's LossOptions::reinit_after (kept at 10, the value its tables were measured
  // with; DefSLAM's code resets on the first lost frame).
  int reinit_after = 10;
  bool Check(std::string* why) const;
};

struct SystemOptions {
  TrackingMode mode = TrackingMode::kSd;
  DefslamOptions defslam;  // mode defslam: the association, and the keyframe rule used
  FrameToFrameOptions step1;
  LocalMapOptions step2;
  // Step 1's optimisation (from the previous frame); step 2 tightens its rounds. The banded
  // solver by default since session 33 (Ceres: --solver ceres, the reference; docs/results.md).
  // Since session 38 the last solve of the rounds goes on to 15 iterations in all at 1e-8
  // (SftOptions::final_round_iterations; mode sd, the DefSLAM baseline keeps five a round):
  // solved that far the run no longer depends on the solver (the stability bar, 8/8 at level
  // 2 against 5/8; docs/results.md "The last solve continued").
  SftOptions sft = [] {
    SftOptions s;
    s.solver = SftSolver::kBanded;
    s.final_round_iterations = 15;
    return s;
  }();
  KeypointOptions keypoints;
  MappingOptions mapping;
  KeyframeOptions keyframes;  // mode sd
  InitOptions init;
  JoinOptions join;
  LossOptions loss;
  RelocalisationOptions relocalisation;  // after a loss (paper III-C)
  int covisible_min_gap =
      10;                  // covisible keyframes of a new template: at least this many frames apart
  int max_points = 400;    // tracked points the keyframes top up to, >= 20
  int mask_margin = 6;     // pixels of dilation of the tool mask for tracking, >= 0
  bool sequential = true;  // mapping in the tracking thread (deterministic) or in its own thread
  bool Check(std::string* why) const;
  // The keyframe rule of the mode.
  const KeyframeOptions& keyframe_rule() const {
    return mode == TrackingMode::kDefslam ? defslam.keyframes : keyframes;
  }
  // Lost frames before a new map, by mode (LossOptions::reinit_after, DefslamOptions).
  int reinit_after() const {
    return mode == TrackingMode::kDefslam ? defslam.reinit_after : loss.reinit_after;
  }
};

// The options as the mode uses them: the DefSLAM baseline keeps five iterations a round, as its
// tables were measured (SftOptions::final_round_iterations is mode sd's; set to anything, the
// baseline holds it at 0). `System` runs with these, and `sdslam run` writes them to run.yaml,
// so that the file says what the run used.
inline SystemOptions ForMode(SystemOptions o) {
  if (o.mode == TrackingMode::kDefslam) o.sft.final_round_iterations = 0;
  return o;
}

}  // namespace sdslam
