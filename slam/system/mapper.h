// What the mapping thread does with a keyframe (paper section III,
// docs/mapping.md): warps to its covisible keyframes, isometric NRSfM, shape-from-normals, scale
// and Sim(3) alignment to the map, and a new template over the keyframe's points. A plain function
// of a self-contained job, so that the threaded and the sequential system run the same code.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/rigid3.h"
#include "slam/deformation/template.h"
#include "slam/deformation/window_ba.h"
#include "slam/system/options.h"

namespace sdslam {

struct MappingJob {
  int keyframe = 0;  // index of the keyframe in the system's list
  int frame = 0;
  bool initial = false;      // the first template: no map to align to, scale = median depth 1
  double plane_depth = 1;    // the plane start's depth (1, or the lost map's after a reset)
  bool plane_start = false;  // a plane even when the first map started from NRSfM (a reset)
  // The plane start's normal in the keyframe's camera frame (unit; +z: fronto-parallel, the
  // original code's): a tilted plane turns about the point at `plane_depth` on the ray of the
  // keyframe points' mean (InitOptions::plane_tilt_search).
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitZ();
  int generation = 0;      // the map it belongs to (a re-initialisation starts a new one)
  Rigid3d cam_from_world;  // of the keyframe (identity for the first)
  Camera camera;
  std::vector<long> ids;           // the points observed in the keyframe
  std::vector<Eigen::Vector2d> x;  // their normalised coordinates there
  std::vector<bool> has_map;       // the map has an estimate of the point (embedded, tracked)
  std::vector<Eigen::Vector3d> map_in_cam;  // that estimate, keyframe camera frame
  // The current template's estimated shape in the keyframe's camera frame (empty for the
  // first): where NRSfM fails, the new template continues it exactly where it reaches.
  MatrixX3d map_nodes_in_cam;
  MatrixX3i map_faces;
  MatrixX3d map_rest_in_world;  // its rest shape (MappingOptions::carry_rest)
  // The template's points the keyframe does not see (untracked there: the local map step 2
  // searches) and the map's estimate of them in the keyframe's camera frame
  // (MappingOptions::carry_untracked).
  std::vector<long> untracked_ids;
  std::vector<Eigen::Vector3d> untracked_in_cam;
  // Covisible keyframes, most recent first: per keyframe, per point, normalised coordinates
  // (NaN where the point was not observed).
  std::vector<std::vector<Eigen::Vector2d>> others;
  // False: the job only adjusts the window (a keyframe that makes no template).
  bool make_template = true;
  // The current template is leaving the view (KeyframeDecision::template_needed): a map-fit
  // template is applied even with MappingOptions::map_fit_only_when_needed.
  bool template_needed = true;
  // How well the map explains what the tracking sees: the mean inlier_fraction (of the local
  // map, docs/metrics.md) over the last tracked frames (MappingOptions::nrsfm_below_map_inliers).
  double map_inlier_fraction = 0;
  // The window adjustment (MappingOptions::window; no views when off): the active template,
  // the map's embedded points (by slot), and the last keyframes made under it, oldest first,
  // this keyframe last.
  int window_template = -1;  // the map's active template index
  Template window_tmpl;
  std::vector<EmbeddedPoint> window_points;
  std::vector<long> window_point_ids;  // per slot
  std::vector<int> window_keyframes;
  std::vector<WindowBaView> window_views;
};

// Where a new template's surface came from.
enum class TemplateSource {
  kNone,    // no template (the job failed)
  kNrsfm,   // NRSfM + shape-from-normals, aligned to the map
  kMapFit,  // NRSfM failed or disagreed: the map's own estimate (its mesh, a smooth fit beyond)
  kPlane,   // the original code's start: a fronto-parallel plane
};
const char* TemplateSourceName(TemplateSource s);  // none | nrsfm | map-fit | plane

// The normal of a plane turned from fronto-parallel (+z) by `ax_deg` about the camera's x axis,
// then `ay_deg` about its y axis (MappingJob::plane_normal; InitOptions::plane_tilt_search and
// `sdslam sft`'s plane_tilt_x_deg / plane_tilt_y_deg use the same convention).
Eigen::Vector3d TiltedPlaneNormal(double ax_deg, double ay_deg);

struct MappingResult {
  bool ok = false;
  TemplateSource method = TemplateSource::kNone;
  std::string message;  // what failed on the way (an NRSfM failure that fell back, ...)
  int keyframe = 0, frame = 0, generation = 0;
  TriangleMesh mesh_in_world;  // the rest shape
  // With MappingOptions::carry_rest: the keyframe's estimate of the new mesh (world frame),
  // where tracking continues from, and how many vertices took the old rest shape.
  MatrixX3d nodes_in_world;
  int rest_carried = 0;
  bool replaces = false;        // a later template (it replaces the map's active one)
  bool template_needed = true;  // MappingJob::template_needed
  // The map explained its local map well enough to skip NRSfM
  // (MappingOptions::nrsfm_below_map_inliers; MappingOptions::map_fit_only_when_needed).
  bool map_explains = false;
  std::vector<long> ids;
  std::vector<EmbeddedPoint> embedding;  // per id; face -1 when outside the mesh
  // MappingJob::untracked_ids on the new mesh: where the ray through each one's estimate
  // meets it at the same depth.
  std::vector<long> carried_ids;
  std::vector<EmbeddedPoint> carried_embedding;
  int nrsfm_points = 0, nrsfm_solved = 0, covisible_used = 0;
  double scale = 1, alignment_rms = 0;  // map_from_surface scale, RMS over depth
  // An NRSfM surface against the map (when both were there): the share of the map's points
  // within the alignment's gate, and the angle between the planes fitted to the map's points
  // and to the aligned surface's at the same pixels (deg).
  double alignment_inliers = 0, alignment_tilt_deg = 0;
  double ms = 0;
  bool template_job = true;  // MappingJob::make_template
  int window_template = -1;
  std::vector<int> window_keyframes;
  WindowBaResult window;  // ok: apply to the map
};

MappingResult RunMappingJob(const MappingJob& job, const MappingOptions& options);

}  // namespace sdslam
