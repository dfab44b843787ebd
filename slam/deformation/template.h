// The shape-at-rest template of deformable tracking (paper eq. 4; DefSLAM's model): a
// triangle mesh with its rest edge lengths and Laplacian weights precomputed once, and map
// points embedded in its faces by barycentric coordinates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/mesh.h"

namespace sdslam {

// How the Laplacian (mean-curvature) vector of a node weighs its neighbours; weights are
// normalised to sum to one, L_i = sum_j w_ij x_j - x_i.
enum class LaplacianWeights { kUniform, kCotangent, kMeanValue };

struct EmbeddedPoint {
  int face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();  // of F(face, 0..2), sum 1
};

struct Template {
  MatrixX3d V_rest;  // #V x 3, world frame
  MatrixX3i F;
  std::vector<std::array<int, 2>> edges;  // unique
  std::vector<double> rest_length;        // per edge
  double mean_edge = 0;                   // metres: the scale that makes energies dimensionless
  struct Ring {                           // an interior node and its one-ring
    int node = 0;
    std::vector<int> neighbours;
    std::vector<double> weights;  // at rest, sum 1
    Eigen::Vector3d rest_laplacian = Eigen::Vector3d::Zero();
  };
  std::vector<Ring> rings;                   // interior nodes only
  std::vector<std::vector<int>> node_faces;  // faces around each node
  std::vector<std::vector<int>> node_neighbours;
  int num_nodes() const { return static_cast<int>(V_rest.rows()); }
};

Template BuildTemplate(const MatrixX3d& V, const MatrixX3i& F, LaplacianWeights weights);

// The Laplacian vector of ring r with positions X and the rest weights.
Eigen::Vector3d RingLaplacian(const Template::Ring& ring, const MatrixX3d& X);

// Nodes of the faces in `faces` grown by `rings` rings of neighbours.
std::vector<int> GrowZone(const Template& t, const std::vector<int>& faces, int rings);

// The point's position: barycentric combination of its face's nodes in X.
inline Eigen::Vector3d PointOnMesh(const MatrixX3i& F, const MatrixX3d& X, const EmbeddedPoint& p) {
  return p.bary[0] * X.row(F(p.face, 0)).transpose() + p.bary[1] * X.row(F(p.face, 1)).transpose() +
         p.bary[2] * X.row(F(p.face, 2)).transpose();
}

// Where the ray s * `ray` (s > 0 not required) meets the plane of the triangle (a, b, c):
// the barycentric coordinates of the hit (of a, b, c; inside the triangle when all >= 0) and
// s. False when the ray is parallel to the plane.
bool RayPlaneHit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& ray, Eigen::Vector3d* bary, double* s);

// The first face of the mesh (vertices X in a camera frame) hit by the ray through the
// normalised image point x, with the exact barycentric coordinates of the hit and its z-depth.
// False when the ray misses every face in front of the camera.
bool EmbedByRay(const MatrixX3i& F, const MatrixX3d& X_in_cam, const Eigen::Vector2d& x,
                EmbeddedPoint* point, double* depth = nullptr);

}  // namespace sdslam
