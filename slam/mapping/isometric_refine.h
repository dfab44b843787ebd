// Isometric depth refinement: after the infinitesimal-planarity NRSfM, the depth of every point
// in every keyframe such that the 3D distances between neighbouring points are the same in all
// keyframes (the surface bends without stretching).
//
// Infinitesimal planarity treats the surface as its tangent plane at each point, which is
// exact for planes and for isometries of small curvature only: when the curvature radius is
// comparable to the depth (a waving cloth seen at 0.75 m) the equations' own error exceeds the
// warps' and the normals come out several degrees off, or no point fits at all. The refinement
// uses no such approximation; what it assumes is that the chord between two neighbours (k
// nearest in the reference image) keeps its length, which holds to (l / R)^2 / 24 for a chord
// of length l on a curvature radius R.
//
// Unknowns: s = log(depth) of each point in each keyframe; residuals, per edge (i, j) of the
// reference image's k-nearest-neighbour graph and other keyframe v:
//   log(|d_i^v y_i^v - d_j^v y_j^v| / |d_i^0 y_i^0 - d_j^0 y_j^0|)
// with y = (u, v, 1) in normalised coordinates: a relative change of edge length.
// The residuals are scale-free (no trivial solution with every depth at zero): one reference
// point's depth is held, and the result rescaled so that the reference depths have mean 1.
// Solved with Ceres (Levenberg-Marquardt, sparse normal Cholesky, analytic Jacobians) on an
// even subset of the points; the dense problem is worse conditioned (docs/mapping.md).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace sdslam {

struct IsometricRefineOptions {
  int neighbours = 8;   // k of the k-nearest-neighbour graph in the reference image
  int iterations = 15;  // Levenberg-Marquardt iterations at most (most of the gain: the first 10)
  // Huber threshold on the log edge-length ratio, 0 for plain least squares (the default): a
  // robust loss caps the cost of the few edges to a held point, so that shrinking every other
  // depth toward zero (a tiny, perfectly isometric copy) becomes a cheap wrong minimum.
  double huber = 0;
  double max_point_rms = 0.03;  // points whose edges' RMS relative change exceeds this fail
  int max_points = 100;         // solved on an even subset of this many; the others interpolated
  double start_pull = 0;        // weight of a pull of each log-depth toward its start (0: none)
  bool Check(std::string* why) const;
};

struct IsometricRefineSummary {
  bool ok = false;
  std::string message;
  int points = 0, views = 0, edges = 0, iterations = 0;
  int good_points = 0;                    // points within max_point_rms
  double initial_rms = 0, final_rms = 0;  // RMS relative edge-length change
  double ms = 0;
};

// `x[v][i]`: normalised coordinates of point i in keyframe v (v = 0 the reference; every view
// holds the same points). `initial_depths[v][i]` (> 0) starts the solver: one vector per
// keyframe, or the reference's only (the others then start as fronto-parallel planes whose
// mean edge length matches the reference's), or none (the reference a plane at depth 1 too).
// Fills `depths[v][i]` (reference mean 1) and `point_ok[i]`; on failure both are left empty.
IsometricRefineSummary RefineIsometric(const std::vector<std::vector<Eigen::Vector2d>>& x,
                                       const std::vector<std::vector<double>>& initial_depths,
                                       const IsometricRefineOptions& options,
                                       std::vector<std::vector<double>>* depths,
                                       std::vector<bool>* point_ok);

// One residual of the refinement and its derivatives (exposed for the Jacobian test): edge
// (i, j) with rays yi, yj in a view and ri, rj in the reference, at log-depths
// s = (s_i^v, s_j^v, s_i^0, s_j^0); `jacobian` (4 values) may be null.
double EdgeLogRatio(const Eigen::Vector3d& yi, const Eigen::Vector3d& yj, const Eigen::Vector3d& ri,
                    const Eigen::Vector3d& rj, const double s[4], double* jacobian);

// The edges of the k-nearest-neighbour graph of `points` (i < j, each once).
std::vector<std::pair<int, int>> NearestNeighbourEdges(const std::vector<Eigen::Vector2d>& points,
                                                       int k);

}  // namespace sdslam
