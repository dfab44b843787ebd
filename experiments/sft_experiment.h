// The shape-from-template experiment (`sdslam sft`): a template is built from the ground-truth
// surface at frame 0 over the visible region (a regular grid), the tracks visible there are
// embedded in it, and every later frame's camera pose and deformation are estimated from the
// previous one by the deformable optimiser, from ground-truth correspondences (with optional
// pixel noise and outliers) or from the gain-bias LK tracker. The result is a run folder
// (docs/formats.md) that `sdslam evaluate` scores.
#pragma once

#include <functional>
#include <string>

#include "core/status.h"
#include "experiments/run_folder.h"
#include "io/run_io.h"
#include "io/sequence.h"
#include "slam/deformation/sft_optimizer.h"
#include "slam/photometric/options.h"

namespace sdslam {

struct SftExperimentOptions {
  // The bench solves every frame from two starts (the previous estimate, and halfway back to
  // rest: SftOptions::restart_blend); the system's default is one start (latency).
  SftExperimentOptions() { sft.restart_blend = 0.5; }
  std::string correspondences = "gt";  // gt | lk
  // The template's geometry: truth (the grid lifted onto the true surface at frame 0) or
  // plane (the same grid on the fronto-parallel plane at the tracks' mean true depth, as the
  // system's plane start makes it; the tracks embedded by their rays).
  std::string template_kind = "truth";
  // plane: the plane turned by these angles about the camera's x and y axes (degrees) through
  // the point at the tracks' mean depth on the ray of the tracks' box centre.
  double plane_tilt_x_deg = 0, plane_tilt_y_deg = 0;
  int grid = 10;        // template nodes per side
  double noise_px = 0;  // gt: Gaussian pixel noise (std. dev.) on the observations
  double outliers = 0;  // gt: fraction of observations replaced by gross outliers (20-60 px off)
  // ... how far off they are, pixels (uniform in [min, max], in a uniform direction)
  double outlier_min_px = 20, outlier_max_px = 60;
  uint64_t seed = 1;   // for noise and outliers
  int max_frames = 0;  // 0 = all
  int max_points = 0;  // embed at most this many tracks (an even subset); 0 = all
  // Diagnostic, not tracking: every frame starts at the true pose and the template's floor (the
  // best nodes for the true points), with the true previous pose for the motion prior; what
  // the run then reports is how far the energy's own minimum lies from the truth.
  bool oracle_start = false;
  // Each frame's nodes start at the previous frame's plus this fraction of their motion over
  // the last frame (a constant-velocity prediction of the deformation; 0: the previous nodes).
  double predict_nodes = 0;
  SftOptions sft;
  TrackerOptions tracker;  // lk: the tracker (gain-bias by default)
  bool Check(std::string* why) const;
};

struct SftExperimentResult {
  RunData run;                    // frames, points, trajectory
  TriangleMesh rest, final_mesh;  // the template at rest and at the last frame
  double mean_ms_per_frame = 0, max_ms_per_frame = 0;
  double mean_inlier_fraction = 0;
  double path_length_m = 0;  // of the true camera
  // The template's floor: per frame, the RMS residual of the best node positions for the true
  // positions of the embedded points (mean over frames, like rmse_mm).
  double representation_rmse_mm = 0;
  // The camera error that floor allows: per frame the pose alone, from the frame's observations
  // (same pixel noise), on those best nodes in the truth's world frame; RMS of the camera
  // centre's error over frames 1.. (no alignment: the nodes carry the truth's gauge and scale).
  double representation_camera_rmse_mm = 0;
  // The world-frame ATE (Sim(3)-aligned, as `sdslam evaluate` computes it) of a perfect estimator
  // whose template is held where the pull toward rest holds it: per frame, the true camera moved
  // by the rigid motion that brings the best nodes closest to rest. What the images cannot tell
  // apart (camera and surface moving rigidly together), and the generator's world frame fixes
  // differently.
  double gauge_ate_mm = 0;
  int lost_frames = 0;
  int restarted_frames = 0;  // frames whose kept solution came from the second start
  double cost_sum = 0;       // the optimiser's final cost summed over the optimised frames
  int embedded_points = 0;
};

Status RunSftExperiment(const SequenceReader& sequence, const SftExperimentOptions& options,
                        SftExperimentResult* result,
                        const std::function<void(int, int)>& progress = nullptr);

}  // namespace sdslam
