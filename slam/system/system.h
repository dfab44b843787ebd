// The SD-DefSLAM system (paper section III, Fig. 2): deformable tracking at frame rate in
// the caller's thread, deformable mapping on keyframes in its own thread (or in the same
// thread, deterministically, in sequential mode).
//
// Per frame: (1) the map points' patches are tracked from the previous frame by the gain-bias
// LK with SSIM rejection, then the camera pose and the template's deformation are optimised;
// (2) the template's points not tracked are projected with that estimate and re-found by the
// homography LK from their reference keyframes (homographies from the current geometry), and
// the optimisation runs again. Keyframes top the points up with new FAST keypoints and feed
// the mapping, whose new templates are swapped in at the start of a later frame.
//
// Initialisation (MappingOptions::initial_plane): by default the original code's start, a
// fronto-parallel plane at depth 1 over the first frame's keypoints, tracked from the first
// frame on (later templates come from NRSfM as keyframes accumulate). Or: the first
// `init_keyframes` keyframes are tracked with LK only (NOT_INITIALIZED), the first template
// comes from NRSfM and shape-from-normals over them (the plane when NRSfM fails), and the
// buffered frames are replayed through the deformable optimisation to reach the current pose.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/rigid3.h"
#include "core/status.h"
#include "core/tracking_state.h"
#include "slam/features/vocabulary.h"
#include "slam/system/options.h"

namespace sdslam {

// Milliseconds per stage of one frame's tracking.
struct StageTimes {
  double pyramid = 0;  // grey conversion, pyramid, mask
  double lk = 0;       // step 1: frame-to-frame gain-bias LK, SSIM included
  double opt1 = 0;     // step 1: deformable optimisation
  double search = 0;   // step 2: local map projection and homography LK, SSIM included
  double opt2 = 0;     // step 2: deformable optimisation
  double keyframe =
      0;  // keypoints, patches, embedding, mapping hand-over (sequential: the mapping too)
  double relocalisation = 0;  // LOST frames: place recognition, PnP, optimisation
  double total = 0;
};

// A map point used by a tracked frame (an inlier of its deformable optimisation).
struct PointEstimate {
  long point_id = 0;  // unique over the run (maps started after a loss continue the count)
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();        // observation, pixels
  Eigen::Vector3d p_in_cam = Eigen::Vector3d::Zero();  // estimate, this frame's camera frame
};

// One association a frame's tracking judged: a map point found in the image by step 1
// (frame-to-frame, or ORB matching) or step 2 (the local-map search), kept by the deformable
// optimisation or rejected by it (a LOST frame's are all rejected).
struct Association {
  long point_id = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  int step = 1;  // 1 or 2
  bool inlier = false;
};

struct FrameResult {
  int frame = 0;
  double timestamp = 0;
  TrackingState state = TrackingState::kNotInitialized;
  bool keyframe = false;
  int n_tracked = 0;                  // points tracked in this frame (both steps)
  int n_inliers = 0;                  // ... that the deformable optimisation kept
  int n_map_points = 0;               // points in the active template
  std::vector<PointEstimate> points;  // the inliers
  bool has_pose = false;
  Rigid3d world_from_cam;
  std::string reason;         // why LOST / NOT_INITIALIZED
  bool new_template = false;  // a template was swapped in at the start of this frame
  int local_map = 0, found_step1 = 0, found_step2 = 0;
  double matched_fraction = 0, inlier_fraction = 0;  // docs/metrics.md, over the local map
  StageTimes ms;
  std::vector<Association> associations;  // step 1's outliers and the final optimisation's
  // With a pose: the active template's nodes at this frame's estimate (camera frame), and the
  // template's number in the run (map/template_NNN_*.ply; -1 without a pose).
  int template_number = -1;
  MatrixX3d nodes_in_cam;
};

struct SystemStats {
  int frames = 0, tracked = 0, lost = 0, keyframes = 0;
  int templates = 0, templates_nrsfm = 0, templates_map_fit = 0, templates_plane = 0;
  int mapping_failed = 0, mapping_skipped_busy = 0;
  int map_fit_not_applied = 0;  // MappingOptions::map_fit_only_when_needed
  int map_fit_gate_lifted = 0;  // ... applied by MappingOptions::map_fit_lift_outside_above
  // Keyframes whose new points JoinOptions::min_map_inliers held back, or let join by
  // JoinOptions::lift_outside_above.
  int join_gate_closed = 0, join_gate_lifted = 0;
  int window_adjustments = 0;  // window adjustments applied (MappingOptions::window)
  int initialized_at = -1;
  int reinitialisations = 0;            // maps started after a loss (reinit_after_lost)
  int relocalisations = 0;              // RELOCALIZED frames
  int relocalisation_attempts = 0;      // LOST frames relocalisation was tried on
  int earlier_map_relocalisations = 0;  // ... of them, into a map closed after an earlier loss
  int rescues = 0, rescues_tried = 0;   // step 1's rigid rescue: kept, and tried
  int step2_rescues = 0;                // frames step 2 alone brought back (step 1 failed)
  double relocalisation_ms_total = 0;
  std::string init_method;
  // The plane start's tilt the search kept (InitOptions::plane_tilt_search), degrees about the
  // first camera's x and y axes; (0, 0) when the fronto-parallel plane stayed.
  std::array<double, 2> plane_tilt_deg = {0, 0};
  double mapping_ms_total = 0, mapping_ms_max = 0;
  std::vector<std::string> mapping_log;  // one line per mapping job
};

class System {
 public:
  // `vocabulary`: the bag of words of relocalisation; needed when
  // options.relocalisation.enabled.
  System(const Camera& camera, const SystemOptions& options,
         std::shared_ptr<const Vocabulary> vocabulary = nullptr);
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  // One frame: BGR or grey 8-bit image of the calibration's size; `mask` empty or CV_8UC1
  // with 255 on tool pixels. Errors only for bad input (wrong size, wrong type).
  Status Track(int index, double timestamp, const cv::Mat& image, const cv::Mat& mask,
               FrameResult* out);
  // Waits for the mapping thread and applies nothing more.
  void Finish();
  const SystemStats& stats() const;
  // Every template made so far (rest shape, world frame) and the active one's last deformed
  // shape, named for map/*.ply.
  std::vector<std::pair<std::string, TriangleMesh>> MapMeshes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sdslam
