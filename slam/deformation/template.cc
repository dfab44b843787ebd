#include "slam/deformation/template.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace sdslam {

Template BuildTemplate(const MatrixX3d& V, const MatrixX3i& F, LaplacianWeights kind) {
  Template t;
  t.V_rest = V;
  t.F = F;
  const int nv = static_cast<int>(V.rows());
  t.node_faces.assign(nv, {});
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      t.node_faces[F(f, k)].push_back(f);
      int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a > b) std::swap(a, b);
      edge_faces[{a, b}].push_back(f);
    }
  t.node_neighbours.assign(nv, {});
  std::vector<bool> boundary(nv, false);
  double sum = 0;
  for (const auto& [e, faces] : edge_faces) {
    t.edges.push_back({e.first, e.second});
    t.rest_length.push_back((V.row(e.first) - V.row(e.second)).norm());
    sum += t.rest_length.back();
    t.node_neighbours[e.first].push_back(e.second);
    t.node_neighbours[e.second].push_back(e.first);
    if (faces.size() != 2) boundary[e.first] = boundary[e.second] = true;
  }
  t.mean_edge = t.edges.empty() ? 1.0 : sum / t.edges.size();
  // Per (node, neighbour): the weights from the two faces sharing the edge.
  for (int i = 0; i < nv; ++i) {
    if (boundary[i] || t.node_neighbours[i].empty()) continue;
    Template::Ring ring;
    ring.node = i;
    const Eigen::Vector3d xi = V.row(i);
    for (int j : t.node_neighbours[i]) {
      int a = std::min(i, j), b = std::max(i, j);
      double w = 0;
      const Eigen::Vector3d xj = V.row(j);
      for (int f : edge_faces[{a, b}]) {
        int k = -1;  // the face's third vertex
        for (int c = 0; c < 3; ++c)
          if (F(f, c) != i && F(f, c) != j) k = F(f, c);
        const Eigen::Vector3d xk = V.row(k);
        switch (kind) {
          case LaplacianWeights::kUniform:
            w = 1;
            break;
          case LaplacianWeights::kCotangent: {
            const Eigen::Vector3d u = xi - xk, v = xj - xk;
            w += 0.5 * u.dot(v) / std::max(u.cross(v).norm(), 1e-12);
            break;
          }
          case LaplacianWeights::kMeanValue: {
            const Eigen::Vector3d u = xj - xi, v = xk - xi;
            const double angle = std::atan2(u.cross(v).norm(), u.dot(v));  // at x_i in this face
            w += std::tan(0.5 * angle) / std::max(u.norm(), 1e-12);
            break;
          }
        }
      }
      ring.neighbours.push_back(j);
      ring.weights.push_back(w);
    }
    double total = 0;
    for (double w : ring.weights) total += w;
    if (!(total > 0)) continue;
    for (double& w : ring.weights) w /= total;
    ring.rest_laplacian = RingLaplacian(ring, V);
    t.rings.push_back(ring);
  }
  return t;
}

Eigen::Vector3d RingLaplacian(const Template::Ring& ring, const MatrixX3d& X) {
  Eigen::Vector3d L = -X.row(ring.node).transpose();
  for (size_t k = 0; k < ring.neighbours.size(); ++k)
    L += ring.weights[k] * X.row(ring.neighbours[k]).transpose();
  return L;
}

std::vector<int> GrowZone(const Template& t, const std::vector<int>& faces, int rings) {
  std::set<int> nodes;
  for (int f : faces)
    for (int k = 0; k < 3; ++k) nodes.insert(t.F(f, k));
  for (int r = 0; r < rings; ++r) {
    std::set<int> grown = nodes;
    for (int n : nodes)
      for (int m : t.node_neighbours[n]) grown.insert(m);
    if (grown.size() == nodes.size()) break;  // the whole connected mesh: more rings add nothing
    nodes.swap(grown);
  }
  return {nodes.begin(), nodes.end()};
}

bool RayPlaneHit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& ray, Eigen::Vector3d* bary, double* s) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double den = n.dot(ray);
  if (std::abs(den) < 1e-15) return false;
  *s = n.dot(a) / den;
  const Eigen::Vector3d q = *s * ray;
  const double area2 = n.squaredNorm();
  const double wa = (b - q).cross(c - q).dot(n) / area2, wb = (c - q).cross(a - q).dot(n) / area2;
  *bary = Eigen::Vector3d(wa, wb, 1 - wa - wb);
  return true;
}

bool EmbedByRay(const MatrixX3i& F, const MatrixX3d& X, const Eigen::Vector2d& x, EmbeddedPoint* p,
                double* depth) {
  const Eigen::Vector3d ray(x.x(), x.y(), 1.0);
  double best = std::numeric_limits<double>::infinity();
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = X.row(F(f, 0)), b = X.row(F(f, 1)), c = X.row(F(f, 2));
    if (!(a.z() > 0 && b.z() > 0 && c.z() > 0)) continue;
    Eigen::Vector3d w;
    double z;  // the hit is z * ray
    if (!RayPlaneHit(a, b, c, ray, &w, &z) || !(z > 0) || z >= best) continue;
    if (w.minCoeff() < -1e-9) continue;
    best = z;
    p->face = f;
    p->bary = w;
  }
  if (!std::isfinite(best)) return false;
  if (depth) *depth = best;
  return true;
}

}  // namespace sdslam
