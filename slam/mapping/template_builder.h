// From a keyframe's estimated surface to a template, and from its arbitrary scale to the map's
// (paper section III, docs/mapping.md): a triangle mesh over the keyframe's
// points, as a regular grid over their region (DefSLAM's way) or as a Delaunay mesh of the
// points themselves (CGAL); then a robust scale and Sim(3) alignment to the map's current
// estimate of the points the keyframe shares with it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/mesh.h"
#include "core/metrics/sim3.h"

namespace sdslam {

enum class TemplateKind { kGrid, kDelaunay };
const char* TemplateKindName(TemplateKind k);
bool ParseTemplateKind(const std::string& s, TemplateKind* k);

struct TemplateBuildOptions {
  TemplateKind kind = TemplateKind::kGrid;
  int grid = 10;          // grid: nodes per side over the points' bounding box
  double margin = 0.02;   // grid: the box grown by this fraction of its size on every side
  double max_edge = 3.0;  // delaunay: drop triangles with an edge longer than this many
                          // median edge lengths (the concave border of the point cloud)
  bool Check(std::string* why) const;
};

// `points`: normalised coordinates in the keyframe; `surface(x)`: the surface point seen at x,
// in the keyframe's camera frame (the mesh's vertices are those points). False (with why) for
// fewer than 3 points, points covering no area or a vertex behind the camera.
bool BuildSurfaceTemplate(const std::vector<Eigen::Vector2d>& points,
                          const std::function<Eigen::Vector3d(const Eigen::Vector2d&)>& surface,
                          const TemplateBuildOptions& options, TriangleMesh* mesh_in_cam,
                          std::string* why);

struct AlignmentOptions {
  int min_points = 8;                // shared points needed
  double gate = 3.0;                 // inliers: residual below gate robust sigmas (MAD)
  double min_inlier_fraction = 0.5;  // fewer inliers: the alignment fails
  int rounds = 3;                    // fit / re-gate rounds
  // The fit after the robust initial scale: false, the scale alone (the only ambiguity of a
  // surface from NRSfM and shape-from-normals in its keyframe's camera, so the new surface
  // keeps its own shape); true, a full Sim(3) (Umeyama), which bends the new surface toward
  // the map's pose and shape.
  bool similarity = false;
  bool Check(std::string* why) const;
};

struct AlignmentResult {
  bool ok = false;
  std::string message;
  Sim3 map_from_surface;  // map point ~ scale * R * surface point + t
  int points = 0, inliers = 0;
  double rms = 0;  // over the inliers, map units
  std::vector<bool> inlier;
};

// Robust initial scale (median ratio of distances to the camera), then the least-squares scale
// (or Sim(3), Umeyama) on the points within the gate, repeated. Both sets in the same camera
// frame.
AlignmentResult AlignSurfaceToMap(const std::vector<Eigen::Vector3d>& surface,
                                  const std::vector<Eigen::Vector3d>& map,
                                  const AlignmentOptions& options);

}  // namespace sdslam
