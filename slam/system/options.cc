#include "slam/system/options.h"

#include "core/check.h"
#include "core/enum_names.h"

namespace sdslam {

bool FrameToFrameOptions::Check(std::string* why) const {
  return CheckOption(
             tracker.model == TrackerModel::kGainBias || tracker.model == TrackerModel::kBasic,
             "tracker.model must be gain-bias or basic", why) &&
         CheckOption(homography_levels >= 1, "homography_levels must be >= 1", why) &&
         CheckOption(rescue_below >= 0 && rescue_below <= 1, "rescue_below must be in [0, 1]",
                     why) &&
         CheckOption(rescue_px > 0, "rescue_px must be > 0", why) &&
         CheckOption(rescue_min_observations >= 6, "rescue_min_observations must be >= 6", why) &&
         CheckOption(prior_levels >= 1, "prior_levels must be >= 1", why) &&
         CheckOption(prior_gate_px > 0, "prior_gate_px must be > 0", why) &&
         CheckOption(prior_fb_px > 0, "prior_fb_px must be > 0", why) &&
         CheckOption(keep_rejected >= 0, "keep_rejected must be >= 0", why) &&
         CheckOption(threads >= 1, "threads must be >= 1", why) &&
         CheckNested(tracker, "tracker", why);
}

bool LocalMapOptions::Check(std::string* why) const {
  return CheckOption(tracker.model == TrackerModel::kHomography ||
                         tracker.model == TrackerModel::kGainBias ||
                         tracker.model == TrackerModel::kBasic,
                     "tracker.model must be homography, gain-bias or basic", why) &&
         CheckOption(max_px > 0, "max_px must be > 0", why) &&
         CheckOption(rescue_shape_weight >= 0, "rescue_shape_weight must be >= 0", why) &&
         CheckOption(
             !refine_thresholds_px.empty() && refine_iterations >= 1,
             "refine_thresholds_px and refine_iterations need at least one round of one iteration",
             why) &&
         CheckOption(min_refine_found >= 1, "min_refine_found must be >= 1", why) &&
         CheckOption(threads >= 1, "threads must be >= 1", why) &&
         CheckNested(tracker, "tracker", why);
}

bool InitOptions::Check(std::string* why) const {
  return CheckOption(keyframes >= 3, "keyframes must be >= 3", why) &&
         CheckOption(keyframe_every >= 1, "keyframe_every must be >= 1", why) &&
         CheckOption(choose_bend_penalty >= 0, "choose_bend_penalty must be >= 0", why) &&
         CheckOption(rival_margin > 0 && rival_margin <= 1, "rival_margin must be in (0, 1]",
                     why) &&
         CheckOption(plane_tilt_min_step_deg > 0 && plane_tilt_step_deg >= plane_tilt_min_step_deg,
                     "plane_tilt_step_deg must be >= plane_tilt_min_step_deg > 0", why) &&
         CheckOption(plane_tilt_max_deg > 0 && plane_tilt_max_deg < 80,
                     "plane_tilt_max_deg must be in (0, 80)", why) &&
         CheckOption(plane_tilt_margin > 0 && plane_tilt_margin <= 1,
                     "plane_tilt_margin must be in (0, 1]", why) &&
         CheckOption(plane_tilt_replay_every >= 1, "plane_tilt_replay_every must be >= 1", why) &&
         CheckOption(plane_tilt_min_baseline >= 0, "plane_tilt_min_baseline must be >= 0", why) &&
         CheckOption(plane_tilt_nrsfm_max_bend >= 0, "plane_tilt_nrsfm_max_bend must be >= 0", why);
}

bool JoinOptions::Check(std::string* why) const {
  return CheckOption(embed_new_below >= 0, "embed_new_below must be >= 0", why) &&
         CheckOption(min_map_inliers >= 0 && min_map_inliers <= 1,
                     "min_map_inliers must be in [0, 1]", why) &&
         CheckOption(lift_outside_above >= 0 && lift_outside_above <= 1,
                     "lift_outside_above must be in [0, 1]", why) &&
         CheckOption(support_rings >= -1, "support_rings must be >= -1", why) &&
         CheckOption(widen_below >= 0, "widen_below must be >= 0", why);
}

bool LossOptions::Check(std::string* why) const {
  return CheckOption(min_inliers >= 6, "min_inliers must be >= 6", why) &&
         CheckOption(min_frame_ncc >= -1 && min_frame_ncc <= 1, "min_frame_ncc must be in [-1, 1]",
                     why) &&
         CheckOption(reinit_after >= 0, "reinit_after must be >= 0", why) &&
         CheckOption(reinit_min_features >= 0, "reinit_min_features must be >= 0", why);
}

const char* TrackingModeName(TrackingMode m) {
  return m == TrackingMode::kDefslam ? "defslam" : "sd";
}

bool ParseTrackingMode(const std::string& s, TrackingMode* m) {
  return ParseByName(s, {TrackingMode::kSd, TrackingMode::kDefslam}, TrackingModeName, m);
}

bool DefslamOptions::Check(std::string* why) const {
  return CheckNested(orb, "orb", why) && CheckNested(match, "match", why) &&
         CheckNested(local_match, "local_match", why) &&
         CheckOption(window_px > 0, "window_px must be > 0", why) &&
         CheckOption(wide_window_px >= window_px, "wide_window_px must be >= window_px", why) &&
         CheckOption(widen_below >= 0, "widen_below must be >= 0", why) &&
         CheckOption(local_window_px > 0, "local_window_px must be > 0", why) &&
         CheckOption(max_descriptors >= 1, "max_descriptors must be >= 1", why) &&
         CheckOption(reinit_after >= 0, "reinit_after must be >= 0", why) &&
         CheckNested(keyframes, "keyframes", why);
}

bool SystemOptions::Check(std::string* why) const {
  return CheckNested(defslam, "defslam", why) && CheckNested(step1, "step1", why) &&
         CheckNested(step2, "step2", why) &&
         CheckOption(step2.rescue_min_points >= loss.min_inliers,
                     "step2.rescue_min_points must be >= loss.min_inliers", why) &&
         CheckNested(keyframes, "keyframes", why) && CheckNested(init, "init", why) &&
         CheckNested(join, "join", why) && CheckNested(loss, "loss", why) &&
         CheckNested(relocalisation, "relocalisation", why) &&
         CheckOption(covisible_min_gap >= 0, "covisible_min_gap must be >= 0", why) &&
         CheckOption(max_points >= 20, "max_points must be >= 20", why) &&
         CheckOption(mask_margin >= 0, "mask_margin must be >= 0", why) &&
         CheckNested(sft, "sft", why) && CheckNested(keypoints, "keypoints", why) &&
         CheckNested(mapping, "mapping", why);
}

}  // namespace sdslam
