#include "experiments/option_fields.h"

#include "experiments/assets.h"

namespace sdslam {

namespace {

std::string P(const std::string& prefix, const char* name) {
  // Appended piece by piece: `prefix + "." + name` trips GCC 12's -Wrestrict (a false positive).
  std::string path = prefix;
  if (!path.empty()) path.push_back('.');
  path.append(name);
  return path;
}

}  // namespace

void AddFields(OptionTable* t, const std::string& p, LkOptions* o) {
  t->Int(P(p, "window"), &o->window, "patch side, pixels, odd, 3..31");
  t->Int(P(p, "levels"), &o->levels, "pyramid levels including full resolution, 1..8");
  t->Int(P(p, "iterations"), &o->iterations, "Gauss-Newton iterations per level");
  t->Double(P(p, "epsilon"), &o->epsilon, "convergence: a step below this, pixels of the level");
  t->Double(P(p, "min_eigenvalue"), &o->min_eigenvalue,
            "smallest eigenvalue of the patch's gradient matrix per pixel; below: untrackable");
  t->Double(P(p, "max_final_step"), &o->max_final_step,
            "a last step larger than this at full resolution is not converged, pixels");
  t->Double(P(p, "min_gain"), &o->min_gain, "plausible range of the patch gain (eq. 2): lowest");
  t->Double(P(p, "max_gain"), &o->max_gain, "plausible range of the patch gain (eq. 2): highest");
}

void AddFields(OptionTable* t, const std::string& p, SsimOptions* o) {
  t->Bool(P(p, "enabled"), &o->enabled, "SSIM rejection of tracks");
  t->Double(P(p, "threshold"), &o->threshold, "reject a track below this SSIM");
  t->Double(P(p, "local_map_threshold"), &o->local_map_threshold,
            "the local-map search's SSIM threshold (paper: 0.75)");
}

void AddFields(OptionTable* t, const std::string& p, TrackerOptions* o) {
  t->Enum(P(p, "model"), &o->model, TrackerModelName, ParseTrackerModel,
          {TrackerModel::kBasic, TrackerModel::kGainBias, TrackerModel::kHomography,
           TrackerModel::kOpenCv},
          "LK model: basic (eq. 1), gain-bias (eq. 2), homography (eq. 3), opencv");
  AddFields(t, P(p, "lk"), &o->lk);
  AddFields(t, P(p, "ssim"), &o->ssim);
}

void AddFields(OptionTable* t, const std::string& p, SftOptions* o) {
  t->Double(P(p, "reprojection_weight"), &o->reprojection_weight, "per observation, pixels^2");
  t->Double(P(p, "huber_px"), &o->huber_px, "Huber threshold of the reprojection, pixels");
  t->Double(P(p, "stretch_weight"), &o->stretch_weight, "stretching: (relative edge change)^2");
  t->Double(P(p, "bending_weight"), &o->bending_weight,
            "bending: (Laplacian change / mean edge)^2");
  t->Enum(P(p, "bending"), &o->bending, BendingFormName, ParseBendingForm,
          {BendingForm::kLength, BendingForm::kVector, BendingForm::kNone},
          "bending form: DefSLAM's |L| change, the vector form, or none");
  t->Double(P(p, "rest_weight"), &o->rest_weight, "pull toward rest: (displacement / mean edge)^2");
  t->Double(P(p, "start_weight"), &o->start_weight,
            "pull toward the nodes the frame starts from: (displacement / mean edge)^2 (0: off)");
  t->Double(P(p, "drift_weight"), &o->drift_weight,
            "rigid placement of the free nodes against rest (a dense block; 0: off)");
  t->Vector(P(p, "camera_prior"), &o->camera_prior,
            "camera motion prior diag(W): rotation rad^-2 (3), translation m^-2 (3)");
  t->Int(P(p, "rings"), &o->rings, "free nodes: the observed faces grown by this many rings");
  t->Doubles(P(p, "outlier_thresholds_px"), &o->outlier_thresholds_px,
             "robust rounds: solve, drop observations above each threshold, pixels");
  t->Int(P(p, "iterations_per_round"), &o->iterations_per_round, "Levenberg-Marquardt iterations");
  t->Double(P(p, "function_tolerance"), &o->function_tolerance,
            "stop a round when a step lowers the cost by less than this, relative");
  t->Int(P(p, "final_round_iterations"), &o->final_round_iterations,
         "the last solve goes on to this many iterations in all (0: as any other round)");
  t->Double(P(p, "final_round_tolerance"), &o->final_round_tolerance,
            "the function tolerance of that continued last solve, relative");
  t->Enum(
      P(p, "linear_solver"), &o->linear_solver, SftLinearSolverName, ParseSftLinearSolver,
      {SftLinearSolver::kSparseCholesky, SftLinearSolver::kCgnr, SftLinearSolver::kDenseCholesky},
      "Ceres' linear solver");
  t->Enum(P(p, "solver"), &o->solver, SftSolverName, ParseSftSolver,
          {SftSolver::kCeres, SftSolver::kBanded},
          "ceres (the reference) or banded (the fast path over the same residuals)");
  t->Bool(P(p, "banded_narrow"), &o->banded_narrow,
          "banded: bending's wide couplings bounded on the diagonal (false: the exact matrix)");
  t->Enum(P(p, "banded_factorisation"), &o->banded_factorisation, BandedFactorisationName,
          ParseBandedFactorisation,
          {BandedFactorisation::kRightLooking, BandedFactorisation::kByRows},
          "banded: right-looking (since session 39) or by-rows (until 38: the same system, "
          "rounded differently, ~3x the time)");
  t->Int(P(p, "num_threads"), &o->num_threads, "Ceres threads");
  t->Double(P(p, "damping_start"), &o->damping_start,
            "banded: Levenberg-Marquardt damping at a round's start (x each unknown's curvature)");
  t->Double(P(p, "damping_down"), &o->damping_down,
            "banded: damping factor after an accepted step");
  t->Double(P(p, "damping_up"), &o->damping_up, "banded: damping factor after a rejected step");
  t->Bool(P(p, "speculative_attempts"), &o->speculative_attempts,
          "banded: each attempt beside the next, more damped one on a second thread (same result)");
  t->Double(P(p, "restart_blend"), &o->restart_blend,
            "a second start, the nodes moved this fraction back to rest (0: one start)");
  t->Int(P(p, "restart_iterations"), &o->restart_iterations,
         "the second start's iterations per round");
  t->Double(P(p, "restart_score_cap_px"), &o->restart_score_cap_px,
            "the starts' consensus score caps each reprojection error here, pixels");
}

void AddFields(OptionTable* t, const std::string& p, KeypointOptions* o) {
  t->Int(P(p, "max_points"), &o->max_points, "new keypoints per keyframe at most");
  t->Int(P(p, "fast_threshold"), &o->fast_threshold, "FAST threshold (halved while too few)");
  t->Int(P(p, "border"), &o->border, "pixels kept free at the image border");
  t->Double(P(p, "min_distance"), &o->min_distance, "pixels from any existing point");
  t->Int(P(p, "buckets"), &o->buckets, "buckets per side; each keeps its strongest corners");
  t->Int(P(p, "mask_margin"), &o->mask_margin, "pixels of dilation of the occluder mask");
}

void AddFields(OptionTable* t, const std::string& p, WarpOptions* o) {
  t->Int(P(p, "grid"), &o->grid, "B-spline cells per side over the points' box, 1..64");
  t->Double(P(p, "smoothness"), &o->smoothness, "bending weight of the warps, relative");
  t->Int(P(p, "robust_iterations"), &o->robust_iterations, "reweighted rounds");
  t->Double(P(p, "huber_px"), &o->huber_px, "Huber threshold, pixels");
  t->Int(P(p, "min_points"), &o->min_points, "fewer correspondences: the fit fails");
}

void AddFields(OptionTable* t, const std::string& p, NrsfmOptions* o) {
  t->Double(P(p, "k_range"), &o->k_range, "multi-start grid over [-k_range, k_range]^2");
  t->Int(P(p, "starts_per_side"), &o->starts_per_side, "starts along each axis");
  t->Int(P(p, "refine_starts"), &o->refine_starts, "Levenberg-Marquardt from this many starts");
  t->Int(P(p, "iterations"), &o->iterations, "Gauss-Newton iterations per start");
  t->Double(P(p, "max_residual"), &o->max_residual, "points above this final residual fail");
  t->Double(P(p, "max_uncertainty"), &o->max_uncertainty,
            "points whose k is less certain than this fail (.inf: no gate)", true);
}

void AddFields(OptionTable* t, const std::string& p, ShapeFromNormalsOptions* o) {
  t->Int(P(p, "grid"), &o->grid, "cells per side over the points' box");
  t->Double(P(p, "smoothness"), &o->smoothness, "bending weight relative to the gradients");
  t->Int(P(p, "min_points"), &o->min_points, "fewer points: the fit fails");
  t->Int(P(p, "robust_rounds"), &o->robust_rounds, "reweighted rounds against wrong normals");
}

void AddFields(OptionTable* t, const std::string& p, IsometricRefineOptions* o) {
  t->Int(P(p, "neighbours"), &o->neighbours, "k of the nearest-neighbour edges");
  t->Int(P(p, "iterations"), &o->iterations, "Levenberg-Marquardt iterations at most");
  t->Double(P(p, "huber"), &o->huber, "Huber threshold, relative edge change (0: none)");
  t->Double(P(p, "max_point_rms"), &o->max_point_rms, "points whose edges change more fail");
  t->Int(P(p, "max_points"), &o->max_points, "solved on an even subset of this many");
  t->Double(P(p, "start_pull"), &o->start_pull, "pull of each log-depth toward its start");
}

void AddFields(OptionTable* t, const std::string& p, TemplateBuildOptions* o) {
  t->Enum(P(p, "kind"), &o->kind, TemplateKindName, ParseTemplateKind,
          {TemplateKind::kGrid, TemplateKind::kDelaunay}, "template mesh: grid or delaunay");
  t->Int(P(p, "grid"), &o->grid, "grid: nodes per side");
  t->Double(P(p, "margin"), &o->margin, "grid: the box grown by this share on every side");
  t->Double(P(p, "max_edge"), &o->max_edge, "delaunay: drop triangles with longer edges");
}

void AddFields(OptionTable* t, const std::string& p, AlignmentOptions* o) {
  t->Int(P(p, "min_points"), &o->min_points, "shared points needed");
  t->Double(P(p, "gate"), &o->gate, "inliers: residual below this many robust sigmas");
  t->Double(P(p, "min_inlier_fraction"), &o->min_inlier_fraction, "fewer inliers: it fails");
  t->Int(P(p, "rounds"), &o->rounds, "fit / re-gate rounds");
  t->Bool(P(p, "similarity"), &o->similarity, "a full Sim(3) instead of the scale alone");
}

void AddFields(OptionTable* t, const std::string& p, WindowBaOptions* o) {
  t->Bool(P(p, "enabled"), &o->enabled,
          "at every keyframe, the rest shape, poses and shapes of the last keyframes adjusted");
  t->Int(P(p, "keyframes"), &o->keyframes, "the window: most recent keyframes of the template");
  t->Int(P(p, "min_points"), &o->min_points, "points seen in two of them, or no adjustment");
  t->Int(P(p, "iterations"), &o->iterations, "Levenberg-Marquardt iterations");
  t->Double(P(p, "huber_px"), &o->huber_px, "robust threshold of the reprojection, pixels");
  t->Double(P(p, "reprojection_weight"), &o->reprojection_weight, "per observation, pixels^2");
  t->Double(P(p, "stretch_weight"), &o->stretch_weight, "relative edge-length change^2, per edge");
  t->Double(P(p, "bending_weight"), &o->bending_weight, "Laplacian change^2, per interior node");
  t->Double(P(p, "rest_weight"), &o->rest_weight, "displacement from rest^2, per node");
  t->Double(P(p, "rest_prior_weight"), &o->rest_prior_weight,
            "the rest shape's change by the adjustment^2, per node (damping)");
  t->Double(P(p, "scale_weight"), &o->scale_weight,
            "the rest shape's total edge length held (scale gauge)");
  t->Double(P(p, "max_rms_ratio"), &o->max_rms_ratio,
            "refused when the reprojection RMS grows by more than this factor");
  t->Double(P(p, "max_rms_px_before"), &o->max_rms_px_before,
            "not adjusted when the observations disagree with the estimate by more (px RMS)");
  t->Int(P(p, "first_keyframes"), &o->first_keyframes,
         "adjusted only at each template's first N keyframes (0: at every keyframe)");
  t->Bool(P(p, "plane_only"), &o->plane_only,
          "adjusted only while the active template is a plane start (not NRSfM's, not a map fit)");
}

void AddFields(OptionTable* t, const std::string& p, MappingOptions* o) {
  AddFields(t, P(p, "warp"), &o->warp);
  AddFields(t, P(p, "nrsfm"), &o->nrsfm);
  AddFields(t, P(p, "sfn"), &o->sfn);
  t->Bool(P(p, "isometric_refine"), &o->isometric_refine,
          "after NRSfM, the keyframes' depths refined by edge-length preservation");
  t->Bool(P(p, "isometric_refine_initial"), &o->isometric_refine_initial,
          "the isometric refinement for the first template's NRSfM only");
  AddFields(t, P(p, "iso"), &o->iso);
  AddFields(t, P(p, "templ"), &o->templ);
  AddFields(t, P(p, "align"), &o->align);
  t->Int(P(p, "covisible_keyframes"), &o->covisible_keyframes, "earlier keyframes for the warps");
  t->Int(P(p, "min_shared_points"), &o->min_shared_points, "points a keyframe shares with them");
  t->Double(P(p, "min_solved_fraction"), &o->min_solved_fraction,
            "NRSfM solving fewer points has failed");
  t->Double(P(p, "max_alignment_rms"), &o->max_alignment_rms,
            "reject an NRSfM surface whose alignment to the map leaves more RMS (share of depth)");
  t->Double(P(p, "max_template_tilt_deg"), &o->max_template_tilt_deg,
            "reject an NRSfM surface whose best-fit plane is tilted more against the map's (deg; "
            "0: no limit)");
  t->Double(P(p, "min_alignment_inliers"), &o->min_alignment_inliers,
            "reject an NRSfM surface that agrees with less of the map's points (share)");
  t->Double(P(p, "nrsfm_below_map_inliers"), &o->nrsfm_below_map_inliers,
            "later templates by NRSfM only while the map explains less than this share of its "
            "local map's points (1: always)");
  t->Double(P(p, "map_fit_smoothness"), &o->map_fit_smoothness,
            "smoothness of the map-fit surface");
  t->Double(P(p, "map_fit_reach_px"), &o->map_fit_reach_px,
            "a map-fit template covers points within this many pixels of the map's (0: all)");
  t->Bool(P(p, "carry_rest"), &o->carry_rest,
          "a later template keeps the replaced one's rest shape where they overlap");
  t->Bool(P(p, "tri_ref_from_estimate"), &o->tri_ref_from_estimate,
          "with carry_rest: the patches' reference triangles from the keyframe's estimate");
  t->Bool(P(p, "reanchor_new_template"), &o->reanchor_new_template,
          "a new template's tracked points take their patches anew");
  t->Bool(P(p, "join_outside_old"), &o->join_outside_old,
          "a new template's new points only where the replaced one does not reach");
  t->Bool(P(p, "carry_untracked"), &o->carry_untracked,
          "a new template keeps the old one's points its keyframe does not see");
  t->Bool(P(p, "map_fit_only_when_needed"), &o->map_fit_only_when_needed,
          "a map-fit later template of a map that explains too little replaces the current one "
          "only when that one leaves the view");
  t->Double(P(p, "map_fit_lift_outside_above"), &o->map_fit_lift_outside_above,
            "... that rule lifted while more than this share of the tracked points lie off the "
            "template (0: never)");
  t->Bool(P(p, "map_fit_on_mesh"), &o->map_fit_on_mesh, "a map-fit template takes the map's mesh");
  t->Double(P(p, "initial_plane_margin"), &o->initial_plane_margin,
            "the plane start's grid beyond the keypoints' box, share per side (0..0.5)");
  t->Bool(P(p, "initial_plane"), &o->initial_plane,
          "the first template: the original code's plane (false: NRSfM over the first keyframes)");
  AddFields(t, P(p, "window"), &o->window);
}

void AddFields(OptionTable* t, const std::string& p, KeyframeOptions* o) {
  t->Enum(P(p, "policy"), &o->policy, KeyframePolicyName, ParseKeyframePolicy,
          {KeyframePolicy::kAdaptive, KeyframePolicy::kFixed},
          "adaptive (few tracked map points / much outside the template) or fixed (the original)");
  t->Int(P(p, "every"), &o->every, "fixed: a keyframe every N frames");
  t->Int(P(p, "template_every"), &o->template_every, "fixed: a new template every M frames");
  t->Double(P(p, "min_tracked"), &o->min_tracked,
            "adaptive: keyframe below this share of the last keyframe's tracked points");
  t->Int(P(p, "max_gap"), &o->max_gap, "adaptive: a keyframe after N frames");
  t->Double(P(p, "outside"), &o->outside,
            "adaptive: new template when this share is outside it or out of view");
  t->Double(
      P(p, "out_of_view"), &o->out_of_view,
      "adaptive: ... or when fewer than this share of its nodes is in view (negative: outside)");
  t->Int(P(p, "max_templates"), &o->max_templates,
         "make at most N templates (the first included); 0: no limit");
}

void AddFields(OptionTable* t, const std::string& p, OrbOptions* o) {
  t->Int(P(p, "features"), &o->features, "ORB features per image at most");
  t->Double(P(p, "scale_factor"), &o->scale_factor, "ORB pyramid scale between levels");
  t->Int(P(p, "levels"), &o->levels, "ORB pyramid levels");
  t->Int(P(p, "fast_threshold"), &o->fast_threshold, "ORB's FAST threshold");
  t->Int(P(p, "min_fast_threshold"), &o->min_fast_threshold,
         "... and the lower one when fewer than half the features are found");
  t->Int(P(p, "edge_threshold"), &o->edge_threshold, "pixels kept free at the border");
  t->Int(P(p, "spread_candidates"), &o->spread_candidates,
         "> 1: detect this many times `features` and keep each level's share spread over the "
         "image (ORB-SLAM's distribution); 1: OpenCV's strongest");
}

void AddFields(OptionTable* t, const std::string& p, OrbMatchOptions* o) {
  t->Int(P(p, "max_distance"), &o->max_distance, "Hamming distance of a match at most");
  t->Double(P(p, "ratio"), &o->ratio, "best below this share of the second best");
  t->Bool(P(p, "check_orientation"), &o->check_orientation,
          "drop matches outside the main bins of rotation change");
}

void AddFields(OptionTable* t, const std::string& p, DefslamOptions* o) {
  AddFields(t, P(p, "orb"), &o->orb);
  AddFields(t, P(p, "match"), &o->match);
  t->Bool(P(p, "motion_model"), &o->motion_model,
          "step 1: predict with the constant-velocity model (false: the last pose)");
  t->Double(P(p, "window_px"), &o->window_px, "step 1: search window around the projection");
  t->Double(P(p, "wide_window_px"), &o->wide_window_px, "step 1: the window when too few matched");
  t->Int(P(p, "widen_below"), &o->widen_below, "step 1: widen the window below N matches");
  t->Double(P(p, "local_window_px"), &o->local_window_px, "step 2: the local map's window");
  AddFields(t, P(p, "local_match"), &o->local_match);
  t->Int(P(p, "max_descriptors"), &o->max_descriptors, "keyframe descriptors kept per point");
  t->Int(P(p, "reinit_after"), &o->reinit_after,
         "after N consecutive LOST frames start a new map (the baseline's loss.reinit_after)");
  AddFields(t, P(p, "keyframes"), &o->keyframes);
}

void AddFields(OptionTable* t, const std::string& p, RelocalisationOptions* o) {
  t->Bool(P(p, "enabled"), &o->enabled, "relocalise after a loss (bag of words, PnP, deformable)");
  t->String(
      P(p, "vocabulary"), &o->vocabulary,
      "bag-of-words vocabulary file; empty: assets/vocabulary/" + std::string(kDefaultVocabulary));
  AddFields(t, P(p, "orb"), &o->orb);
  t->Int(P(p, "max_candidates"), &o->max_candidates, "keyframes tried per lost frame");
  t->Double(P(p, "min_score_ratio"), &o->min_score_ratio,
            "... scoring at least this share of the best");
  t->Double(P(p, "link_px"), &o->link_px,
            "sd mode: a keyframe's ORB feature describes the point tracked within N pixels");
  t->Int(P(p, "max_distance"), &o->max_distance, "Hamming distance of a match at most");
  t->Double(P(p, "ratio"), &o->ratio, "best below this share of the second best");
  t->Int(P(p, "vocabulary_levels_up"), &o->vocabulary_levels_up,
         "matches within the vocabulary node this many levels above the words");
  t->Int(P(p, "min_matches"), &o->min_matches, "matches to map points a candidate needs");
  t->Double(P(p, "pnp_threshold_px"), &o->pnp_threshold_px,
            "PnP RANSAC inlier threshold, pixels (loosened for deformation)");
  t->Int(P(p, "pnp_iterations"), &o->pnp_iterations, "PnP RANSAC iterations");
  t->Int(P(p, "min_pnp_inliers"), &o->min_pnp_inliers, "PnP inliers at least");
  t->Int(P(p, "min_inliers"), &o->min_inliers,
         "inliers of the deformable optimisation that accept a relocalisation");
  t->Int(P(p, "earlier_maps"), &o->earlier_maps,
         "maps closed after a loss kept for relocalisation (newest first); 0: dropped");
}

void AddFields(OptionTable* t, const std::string& p, SystemOptions* o) {
  t->Enum(P(p, "mode"), &o->mode, TrackingModeName, ParseTrackingMode,
          {TrackingMode::kSd, TrackingMode::kDefslam},
          "data association: sd (photometric, the paper) | defslam (ORB by projection)");
  AddFields(t, P(p, "defslam"), &o->defslam);
  AddFields(t, P(p, "step1.tracker"), &o->step1.tracker);
  t->Bool(P(p, "step1.homography"), &o->step1.homography,
          "step 1 warps the patch by the last estimate's homography (eq. 3)");
  t->Int(P(p, "step1.homography_levels"), &o->step1.homography_levels,
         "levels of that warped step");
  t->Double(P(p, "step1.rescue_below"), &o->step1.rescue_below,
            "sd: below this share of inliers, PnP RANSAC on the last estimate restarts the "
            "optimisation; 0: off");
  t->Double(P(p, "step1.rescue_px"), &o->step1.rescue_px, "that PnP's inlier threshold, pixels");
  t->Int(P(p, "step1.rescue_min_observations"), &o->step1.rescue_min_observations,
         "no rescue with fewer step-1 observations");
  t->Bool(P(p, "step1.flow_prior"), &o->step1.flow_prior,
          "step 1 starts each point where the previous image's flow (forward-backward LK) puts it");
  t->Int(P(p, "step1.keep_rejected"), &o->step1.keep_rejected,
         "frames a point rejected by the optimisation goes on being tracked; 0: dropped");
  t->Bool(P(p, "step1.rejoin_by_residual"), &o->step1.rejoin_by_residual,
          "those points stay out of the optimisations and rejoin where the estimate fits them");
  t->Bool(P(p, "step1.prior_fallback"), &o->step1.prior_fallback,
          "where the reference patch fails, the flow prior is the track");
  t->Int(P(p, "step1.prior_levels"), &o->step1.prior_levels,
         "levels of the warped step from that prior");
  t->Double(P(p, "step1.prior_gate_px"), &o->step1.prior_gate_px,
            "a track further than this from the prior is dropped, pixels");
  t->Double(P(p, "step1.prior_fb_px"), &o->step1.prior_fb_px,
            "forward-backward error above which the prior fails, pixels");
  t->Int(P(p, "step1.threads"), &o->step1.threads,
         "threads that track the points (the same tracks with any count)");
  AddFields(t, P(p, "step2.tracker"), &o->step2.tracker);
  t->Int(P(p, "step2.threads"), &o->step2.threads,
         "threads that re-find the points (the same points with any count)");
  t->Double(P(p, "step2.max_px"), &o->step2.max_px,
            "a re-found point further than this from its projection is dropped, pixels");
  t->Doubles(P(p, "step2.refine_thresholds_px"), &o->step2.refine_thresholds_px,
             "step 2's optimisation rounds, pixels");
  t->Bool(P(p, "step2.enabled"), &o->step2.enabled,
          "step 2 re-finds the local map's untracked points (false: ablation)");
  t->Int(P(p, "step2.refine_iterations"), &o->step2.refine_iterations, "iterations per round");
  t->Bool(P(p, "step2.refine"), &o->step2.refine,
          "sd: the optimisation again with step 2's re-found points after a step 1 that kept "
          "its frame (the paper); false: they join unjudged (defslam always runs it)");
  t->Int(P(p, "step2.min_refine_found"), &o->step2.min_refine_found,
         "with refine: step 2's optimisation runs when it re-found at least this many");
  t->Int(P(p, "step2.rescue_min_points"), &o->step2.rescue_min_points,
         "re-found points that bring a frame back when step 1 failed");
  t->Double(P(p, "step2.rescue_shape_weight"), &o->step2.rescue_shape_weight,
            "sd: such a frame's nodes pulled toward the last tracked frame's shape, "
            "(displacement / mean edge)^2 (0: off)");
  t->Bool(P(p, "step2.rescue_keeps_shape"), &o->step2.rescue_keeps_shape,
          "a frame step 2 alone brought back keeps the last tracked frame's shape (its pose from "
          "the optimisation)");
  AddFields(t, P(p, "sft"), &o->sft);
  AddFields(t, P(p, "keypoints"), &o->keypoints);
  AddFields(t, P(p, "mapping"), &o->mapping);
  AddFields(t, P(p, "keyframes"), &o->keyframes);
  t->Int(P(p, "init.keyframes"), &o->init.keyframes, "keyframes of the initial NRSfM");
  t->Int(P(p, "init.keyframe_every"), &o->init.keyframe_every, "frames between them");
  t->Bool(P(p, "init.choose"), &o->init.choose,
          "nrsfm start: also replay a plane start and keep the template whose replay costs less");
  t->Double(P(p, "init.choose_bend_penalty"), &o->init.choose_bend_penalty,
            "init.choose: the NRSfM start's cost weighed up by 1 + this x its non-planarity");
  t->Bool(P(p, "init.rival"), &o->init.rival,
          "plane start: the NRSfM start built beside it over the first keyframes, replacing it "
          "when its replay costs less (with init.choose_bend_penalty)");
  t->Double(P(p, "init.rival_margin"), &o->init.rival_margin,
            "init.rival: the NRSfM start's weighed cost must be below this x the plane's");
  t->Bool(P(p, "init.rival_refine"), &o->init.rival_refine,
          "init.rival: its NRSfM with the isometric refinement");
  t->Bool(P(p, "init.plane_tilt_search"), &o->init.plane_tilt_search,
          "init.rival: tilted planes replayed too, the best replacing the fronto-parallel one");
  t->Double(P(p, "init.plane_tilt_step_deg"), &o->init.plane_tilt_step_deg,
            "init.plane_tilt_search: the compass search's first step, degrees");
  t->Double(P(p, "init.plane_tilt_min_step_deg"), &o->init.plane_tilt_min_step_deg,
            "init.plane_tilt_search: ... halved down to this step, degrees");
  t->Double(P(p, "init.plane_tilt_max_deg"), &o->init.plane_tilt_max_deg,
            "init.plane_tilt_search: ... within this angle of fronto-parallel, degrees");
  t->Double(P(p, "init.plane_tilt_margin"), &o->init.plane_tilt_margin,
            "init.plane_tilt_search: a tilted plane is kept below this x the plane's replay cost");
  t->Int(P(p, "init.plane_tilt_replay_every"), &o->init.plane_tilt_replay_every,
         "init.plane_tilt_search: the tilted planes replayed over every N-th buffered frame");
  t->Double(P(p, "init.plane_tilt_min_baseline"), &o->init.plane_tilt_min_baseline,
            "init.plane_tilt_search: only when the camera moved this share of the plane's depth");
  t->Double(P(p, "init.plane_tilt_nrsfm_max_bend"), &o->init.plane_tilt_nrsfm_max_bend,
            "init.plane_tilt_search: a turned plane may replace an NRSfM start this planar");
  t->Bool(P(p, "join.embed_new_points"), &o->join.embed_new_points,
          "new keypoints join the current template (false: they wait for the next)");
  t->Int(P(p, "join.embed_new_below"), &o->join.embed_new_below,
         "... only while fewer than N of its points are tracked; 0: always");
  t->Int(P(p, "join.support_rings"), &o->join.support_rings,
         "... only onto faces within N rings of the frame's inliers; -1: anywhere");
  t->Int(P(p, "join.widen_below"), &o->join.widen_below,
         "... one ring further while fewer than N template points are tracked");
  t->Double(P(p, "join.min_map_inliers"), &o->join.min_map_inliers,
            "new points join only while the map explains this share of its local map (0: always)");
  t->Double(P(p, "join.lift_outside_above"), &o->join.lift_outside_above,
            "... that gate lifted while more than this share of the tracked points lie off the "
            "template (0: never)");
  t->Int(P(p, "loss.min_inliers"), &o->loss.min_inliers, "fewer inliers: LOST");
  t->Double(P(p, "loss.min_frame_ncc"), &o->loss.min_frame_ncc,
            "a frame correlating less with the previous one is an abrupt change: LOST");
  t->Int(P(p, "loss.reinit_after"), &o->loss.reinit_after,
         "sd: after N consecutive LOST frames start a new map; 0: stay LOST");
  t->Int(P(p, "loss.reinit_min_features"), &o->loss.reinit_min_features,
         "with relocalisation, only LOST frames with this many ORB features count toward it");
  AddFields(t, P(p, "relocalisation"), &o->relocalisation);
  t->Int(P(p, "covisible_min_gap"), &o->covisible_min_gap,
         "covisible keyframes of a new template at least this many frames apart");
  t->Int(P(p, "max_points"), &o->max_points, "tracked points the keyframes top up to");
  t->Int(P(p, "mask_margin"), &o->mask_margin, "pixels of dilation of the tool mask");
  t->Bool(P(p, "sequential"), &o->sequential,
          "mapping in the tracking thread: deterministic, identical files every run");
}

}  // namespace sdslam
