#include "slam/mapping/template_builder.h"

#include "core/check.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Eigenvalues>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

namespace sdslam {

const char* TemplateKindName(TemplateKind k) {
  return k == TemplateKind::kGrid ? "grid" : "delaunay";
}

bool ParseTemplateKind(const std::string& s, TemplateKind* k) {
  if (s == "grid")
    *k = TemplateKind::kGrid;
  else if (s == "delaunay")
    *k = TemplateKind::kDelaunay;
  else
    return false;
  return true;
}

bool TemplateBuildOptions::Check(std::string* why) const {
  return CheckOption(grid >= 2 && grid <= 100, "grid must be in 2..100", why) &&
         CheckOption(margin >= 0 && margin <= 0.5, "margin must be in [0, 0.5]", why) &&
         CheckOption(max_edge > 1, "max_edge must be > 1 median edge", why);
}

bool AlignmentOptions::Check(std::string* why) const {
  return CheckOption(min_points >= 3, "min_points must be >= 3", why) &&
         CheckOption(gate > 0, "gate must be > 0", why) &&
         CheckOption(min_inlier_fraction > 0 && min_inlier_fraction <= 1,
                     "min_inlier_fraction must be in (0, 1]", why) &&
         CheckOption(rounds >= 1, "rounds must be >= 1", why);
}

namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

bool DelaunayFaces(const std::vector<Eigen::Vector2d>& points, double max_edge, MatrixX3i* F) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb>;
  using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;
  std::vector<std::pair<K::Point_2, int>> in;
  for (size_t i = 0; i < points.size(); ++i)
    in.emplace_back(K::Point_2(points[i].x(), points[i].y()), static_cast<int>(i));
  Delaunay dt(in.begin(), in.end());
  std::vector<std::array<int, 3>> faces;
  std::vector<double> edges;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    // CGAL winds counter-clockwise with y up; the image's y points down, so reverse to match
    // the grid's winding.
    faces.push_back({f->vertex(0)->info(), f->vertex(2)->info(), f->vertex(1)->info()});
    for (int k = 0; k < 3; ++k)
      edges.push_back((points[faces.back()[k]] - points[faces.back()[(k + 1) % 3]]).norm());
  }
  if (faces.empty()) return false;
  const double limit = max_edge * Median(edges);
  std::vector<std::array<int, 3>> kept;
  for (const auto& f : faces) {
    bool ok = true;
    for (int k = 0; k < 3; ++k) ok = ok && (points[f[k]] - points[f[(k + 1) % 3]]).norm() <= limit;
    if (ok) kept.push_back(f);
  }
  if (kept.empty()) return false;
  F->resize(static_cast<int>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i)
    F->row(static_cast<int>(i)) << kept[i][0], kept[i][1], kept[i][2];
  return true;
}

}  // namespace

bool BuildSurfaceTemplate(const std::vector<Eigen::Vector2d>& points,
                          const std::function<Eigen::Vector3d(const Eigen::Vector2d&)>& surface,
                          const TemplateBuildOptions& o, TriangleMesh* mesh, std::string* why) {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (!o.Check(why)) return false;
  if (points.size() < 3) return fail("a template needs at least 3 points");
  Eigen::Vector2d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!((hi - lo).minCoeff() > 1e-9)) return fail("the points cover no area");
  {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : points) mean += p / points.size();
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (const auto& p : points) C += (p - mean) * (p - mean).transpose();
    const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(C).eigenvalues();
    if (!(ev[0] > 1e-6 * ev[1])) return fail("the points are (nearly) collinear");
  }
  if (o.kind == TemplateKind::kGrid) {
    const Eigen::Vector2d pad = o.margin * (hi - lo);
    lo -= pad;
    hi += pad;
    *mesh = MakeGridMesh(o.grid, o.grid, [&](double u, double v) {
      const Eigen::Vector2d x(lo.x() + u * (hi.x() - lo.x()), lo.y() + v * (hi.y() - lo.y()));
      return surface(x);
    });
  } else {
    // Duplicates break nothing in CGAL but leave unused vertices: drop them first.
    std::map<std::pair<double, double>, int> unique;
    std::vector<Eigen::Vector2d> pts;
    for (const auto& p : points)
      if (unique.emplace(std::make_pair(p.x(), p.y()), static_cast<int>(pts.size())).second)
        pts.push_back(p);
    if (pts.size() < 3) return fail("a Delaunay template needs 3 distinct points");
    MatrixX3i F;
    if (!DelaunayFaces(pts, o.max_edge, &F)) return fail("the points are collinear: no triangles");
    // Keep only vertices used by a face.
    std::vector<int> remap(pts.size(), -1);
    int n = 0;
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        if (remap[F(f, k)] < 0) remap[F(f, k)] = n++;
    mesh->V.resize(n, 3);
    mesh->UV.resize(n, 2);
    for (size_t i = 0; i < pts.size(); ++i) {
      if (remap[i] < 0) continue;
      mesh->V.row(remap[i]) = surface(pts[i]).transpose();
      mesh->UV.row(remap[i]) << (pts[i].x() - lo.x()) / (hi.x() - lo.x()),
          (pts[i].y() - lo.y()) / (hi.y() - lo.y());
    }
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) F(f, k) = remap[F(f, k)];
    mesh->F = F;
  }
  for (int i = 0; i < mesh->V.rows(); ++i)
    if (!(mesh->V(i, 2) > 0) || !std::isfinite(mesh->V(i, 2)))
      return fail("the surface has a vertex behind the camera or at infinity");
  return true;
}

AlignmentResult AlignSurfaceToMap(const std::vector<Eigen::Vector3d>& surface,
                                  const std::vector<Eigen::Vector3d>& map,
                                  const AlignmentOptions& o) {
  AlignmentResult r;
  std::string why;
  if (!o.Check(&why)) {
    r.message = why;
    return r;
  }
  const size_t n = surface.size();
  r.points = static_cast<int>(n);
  if (map.size() != n || static_cast<int>(n) < o.min_points) {
    r.message = "too few points shared with the map (" + std::to_string(n) + ")";
    return r;
  }
  std::vector<double> ratio;
  for (size_t i = 0; i < n; ++i)
    if (surface[i].norm() > 0) ratio.push_back(map[i].norm() / surface[i].norm());
  if (ratio.size() < 3) {
    r.message = "degenerate surface points";
    return r;
  }
  Sim3 T;
  T.scale = Median(ratio);
  std::vector<double> res(n);
  r.inlier.assign(n, true);
  for (int round = 0; round <= o.rounds; ++round) {
    for (size_t i = 0; i < n; ++i) res[i] = (T * surface[i] - map[i]).norm();
    // Robust sigma of the residuals (MAD), floored by a small fraction of the scene depth so
    // that an exact fit does not reject the last rounding error.
    std::vector<double> dev = res;
    const double med = Median(dev);
    for (double& d : dev) d = std::abs(d - med);
    double scene = 0;
    for (const auto& p : map) scene += p.norm();
    const double sigma = std::max(1.4826 * Median(dev) + med / 3, 1e-6 * scene / n);
    std::vector<Eigen::Vector3d> src, dst;
    for (size_t i = 0; i < n; ++i) {
      r.inlier[i] = res[i] <= o.gate * sigma;
      if (r.inlier[i]) {
        src.push_back(surface[i]);
        dst.push_back(map[i]);
      }
    }
    r.inliers = static_cast<int>(src.size());
    if (round == o.rounds) break;
    Sim3 next;
    bool fitted = static_cast<int>(src.size()) >= o.min_points;
    if (fitted && o.similarity) {
      fitted = AlignUmeyama(src, dst, true, &next);
    } else if (fitted) {
      double num = 0, den = 0;
      for (size_t i = 0; i < src.size(); ++i) {
        num += src[i].dot(dst[i]);
        den += src[i].squaredNorm();
      }
      fitted = den > 0 && num > 0;
      next.scale = fitted ? num / den : 1;
    }
    if (!fitted) {
      r.message =
          "too few consistent points for the alignment (" + std::to_string(src.size()) + ")";
      return r;
    }
    T = next;
  }
  double sse = 0;
  for (size_t i = 0; i < n; ++i)
    if (r.inlier[i]) sse += res[i] * res[i];
  r.rms = r.inliers ? std::sqrt(sse / r.inliers) : 0;
  r.map_from_surface = T;
  if (r.inliers < o.min_inlier_fraction * n) {
    r.message = "only " + std::to_string(r.inliers) + " of " + std::to_string(n) +
                " points agree with the map after alignment";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace sdslam
