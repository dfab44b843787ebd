// Isometric NRSfM on a sheet bent isometrically into cylinders of different radii and seen by
// different cameras: the normals of the reference view must come back.
#include "slam/mapping/nrsfm.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/random.h"
#include "slam/mapping/isometric_refine.h"
#include "slam/mapping/shape_from_normals.h"

namespace sdslam {
namespace {

struct View {
  double radius;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;  // cam_from_sheet
};

// The sheet point with arc-length coordinates (s, t), bent into a cylinder of radius r.
Eigen::Vector3d Sheet(double s, double t, double r) {
  return {r * std::sin(s / r), t, r * (1 - std::cos(s / r))};
}
Eigen::Vector3d SheetNormal(double s, double r) {
  const Eigen::Vector3d ds(std::cos(s / r), 0, std::sin(s / r)), dt(0, 1, 0);
  return ds.cross(dt).normalized();
}

std::vector<View> Views(double radius_scale) {
  auto rot = [](double ax, double ay, double az) {
    return (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  };
  const double k = radius_scale;
  return {{0.35 * k, rot(0.1, -0.2, 0.0), {0.02, 0.0, 0.5}},
          {0.6 * k, rot(-0.15, 0.25, 0.1), {-0.03, 0.02, 0.55}},
          {0.25 * k, rot(0.2, 0.1, -0.15), {0.0, -0.02, 0.45}},
          {1.5 * k, rot(0.0, -0.3, 0.05), {0.04, 0.01, 0.6}}};
}

// Median and 90th-percentile normal errors (degrees) over the interior points of the reference
// view, for cylinders of radii scaled by `radius_scale` (base radii 0.25-1.5 m at 0.5 m).
struct SheetCase {
  std::vector<Eigen::Vector2d> x0;              // reference view, normalised
  std::vector<double> depth0;                   // true z-depth in the reference view
  std::vector<std::vector<Eigen::Vector2d>> x;  // every view (0 = reference), normalised
  std::vector<std::vector<double>> depth;       // true z-depth in every view
  std::vector<Eigen::Vector3d> true_normal;
  std::vector<bool> interior;
  std::vector<NrsfmPoint> nrsfm;
};
SheetCase Solve(double radius_scale);

std::pair<double, double> NormalErrors(double radius_scale) {
  const SheetCase c = Solve(radius_scale);
  std::vector<double> err;
  for (size_t p = 0; p < c.nrsfm.size(); ++p) {
    if (!c.interior[p]) continue;
    EXPECT_TRUE(c.nrsfm[p].ok) << "point " << p << " residual " << c.nrsfm[p].residual;
    err.push_back(std::acos(std::clamp(c.nrsfm[p].normal.dot(c.true_normal[p]), -1.0, 1.0)) * 180 /
                  M_PI);
  }
  std::sort(err.begin(), err.end());
  return {err[err.size() / 2], err[err.size() * 9 / 10]};
}

SheetCase Solve(double radius_scale) {
  SheetCase c;
  const std::vector<View> views = Views(radius_scale);
  std::vector<std::vector<Eigen::Vector2d>>& x = c.x;
  x.resize(views.size());
  c.depth.resize(views.size());
  std::vector<Eigen::Vector3d>& true_normal = c.true_normal;
  std::vector<bool>& interior = c.interior;
  for (int i = 0; i < 25; ++i)
    for (int j = 0; j < 25; ++j) {
      const double s = -0.12 + 0.24 * i / 24, t = -0.12 + 0.24 * j / 24;
      for (size_t v = 0; v < views.size(); ++v) {
        const Eigen::Vector3d p = views[v].R * Sheet(s, t, views[v].radius) + views[v].t;
        x[v].push_back(p.head<2>() / p.z());
        c.depth[v].push_back(p.z());
      }
      Eigen::Vector3d n = views[0].R * SheetNormal(s, views[0].radius);
      const Eigen::Vector3d p0 = views[0].R * Sheet(s, t, views[0].radius) + views[0].t;
      if (n.dot(p0) > 0) n = -n;
      true_normal.push_back(n);
      c.depth0.push_back(p0.z());
      interior.push_back(i >= 3 && i <= 21 && j >= 3 && j <= 21);
    }
  WarpOptions wo;
  wo.grid = 8;
  wo.smoothness = 1e-7;
  wo.huber_px = 1e-3;  // normalised units
  std::vector<SplineWarp> warps(views.size() - 1);
  for (size_t v = 1; v < views.size(); ++v) EXPECT_TRUE(warps[v - 1].Fit(x[0], x[v], wo).ok);
  const NrsfmSummary s = SolveNormals(x[0], warps, NrsfmOptions(), &c.nrsfm);
  EXPECT_TRUE(s.ok) << s.message;
  c.x0 = x[0];
  return c;
}

// RMS depth error (percent of the mean depth) of a surface against the truth after the best scale.
double DepthErrorPercent(const DepthSurface& d, const SheetCase& c) {
  double num = 0, den = 0, mean = 0;
  int n = 0;
  for (size_t p = 0; p < c.x0.size(); ++p)
    if (c.interior[p]) {
      num += d.Depth(c.x0[p]) * c.depth0[p];
      den += d.Depth(c.x0[p]) * d.Depth(c.x0[p]);
      mean += c.depth0[p];
      ++n;
    }
  const double s = num / den;
  double sse = 0;
  for (size_t p = 0; p < c.x0.size(); ++p)
    if (c.interior[p]) sse += std::pow(s * d.Depth(c.x0[p]) - c.depth0[p], 2);
  return 100 * std::sqrt(sse / n) / (mean / n);
}

TEST(Nrsfm, ExactForAPlaneSeenFromSeveralViews) {
  const auto [median, p90] = NormalErrors(1e6);  // radii of 250 km: a plane
  EXPECT_LT(median, 0.05);
  EXPECT_LT(p90, 0.1);
}

// Infinitesimal planarity is an approximation: the error grows with the curvature relative to
// the depth (measured: 0.9 deg for radii 2-12 m, 1.8 deg for 1-6 m, 3.5 deg for 0.5-3 m,
// 6.6 deg for 0.25-1.5 m, all at 0.5 m).
TEST(Nrsfm, RecoversTheNormalsOfAnIsometricallyBentSheet) {
  const auto [median, p90] = NormalErrors(4);  // radii 1.0-6 m, seen from about 0.5 m
  EXPECT_LT(median, 3.0);
  EXPECT_LT(p90, 4.0);
}

TEST(ShapeFromNormals, IntegratesTrueNormalsToTheShape) {
  const SheetCase c = Solve(1.0);  // strongly bent: radii 0.25-1.5 m
  std::vector<Eigen::Vector2d> k;
  for (size_t p = 0; p < c.x0.size(); ++p) {
    const Eigen::Vector3d e(c.x0[p].x(), c.x0[p].y(), 1);
    k.push_back(c.true_normal[p].head<2>() / c.true_normal[p].dot(e));
  }
  DepthSurface d;
  ASSERT_TRUE(d.Fit(c.x0, k, {}, ShapeFromNormalsOptions()).ok);
  EXPECT_LT(DepthErrorPercent(d, c), 0.1);
}

TEST(ShapeFromNormals, NrsfmNormalsGiveTheShapeWithinOnePercent) {
  const SheetCase c = Solve(4);
  std::vector<Eigen::Vector2d> pts, k;
  for (size_t p = 0; p < c.x0.size(); ++p)
    if (c.nrsfm[p].ok) {
      pts.push_back(c.x0[p]);
      k.push_back(c.nrsfm[p].k);
    }
  DepthSurface d;
  ASSERT_TRUE(d.Fit(pts, k, {}, ShapeFromNormalsOptions()).ok);
  EXPECT_LT(DepthErrorPercent(d, c), 1.0);
}

TEST(Nrsfm, NeedsTwoWarps) {
  std::vector<NrsfmPoint> out;
  const NrsfmSummary s = SolveNormals({{0, 0}}, {SplineWarp()}, NrsfmOptions(), &out);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("at least two warps"), std::string::npos);
}

}  // namespace
}  // namespace sdslam

namespace sdslam {
namespace {

TEST(Nrsfm, AnalyticJacobianMatchesCentralDifferences) {
  Rng rng(17);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector2d x(rng.Uniform(-0.4, 0.4), rng.Uniform(-0.3, 0.3)),
        k(rng.Uniform(-3, 3), rng.Uniform(-3, 3));
    const Eigen::Vector2d y =
        x + Eigen::Vector2d(rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05));
    Eigen::Matrix2d J;
    J << 1 + rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1),
        1 + rng.Uniform(-0.1, 0.1);
    const Eigen::Vector2d hxx(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5)),
        hxy(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5)),
        hyy(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5));
    Eigen::Matrix2d D;
    const Eigen::Vector2d r = IsometryResidualsJacobian(x, k, y, J, hxx, hxy, hyy, &D);
    EXPECT_LT((r - IsometryResiduals(x, k, y, J, hxx, hxy, hyy)).norm(), 1e-14);
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d d = Eigen::Vector2d::Zero();
      d[c] = 1e-6;
      const Eigen::Vector2d num = (IsometryResiduals(x, k + d, y, J, hxx, hxy, hyy) -
                                   IsometryResiduals(x, k - d, y, J, hxx, hxy, hyy)) /
                                  2e-6;
      EXPECT_LT((D.col(c) - num).norm(), 1e-6 * (1 + num.norm()))
          << "trial " << trial << " column " << c;
    }
  }
}

}  // namespace
}  // namespace sdslam

namespace sdslam {
namespace {

// The isometric refinement on the same sheets: every view's depths, up to one common scale.
struct Refined {
  IsometricRefineSummary summary;
  double depth_error_percent = 0;  // worst view, interior points, after one common scale
  double median_normal_deg = 0;    // reference, from a surface through the refined depths
};

Refined Refine(const SheetCase& c, const IsometricRefineOptions& o,
               const std::vector<std::vector<double>>& init = {}) {
  Refined r;
  std::vector<std::vector<double>> d;
  std::vector<bool> ok;
  r.summary = RefineIsometric(c.x, init, o, &d, &ok);
  if (!r.summary.ok) return r;
  // One scale for all views: the refinement must get their relative scales right too.
  double num = 0, den = 0;
  for (size_t v = 0; v < c.x.size(); ++v)
    for (size_t p = 0; p < c.x0.size(); ++p)
      if (c.interior[p]) {
        num += d[v][p] * c.depth[v][p];
        den += d[v][p] * d[v][p];
      }
  const double s = num / den;
  for (size_t v = 0; v < c.x.size(); ++v) {
    double sse = 0, mean = 0;
    int n = 0;
    for (size_t p = 0; p < c.x0.size(); ++p)
      if (c.interior[p]) {
        EXPECT_TRUE(ok[p]) << "view " << v << " point " << p;
        sse += std::pow(s * d[v][p] - c.depth[v][p], 2);
        mean += c.depth[v][p];
        ++n;
      }
    r.depth_error_percent = std::max(r.depth_error_percent, 100 * std::sqrt(sse / n) / (mean / n));
  }
  DepthSurface surf;
  std::vector<Eigen::Vector2d> px;
  std::vector<double> pd;
  for (size_t p = 0; p < c.x0.size(); ++p)
    if (ok[p]) {
      px.push_back(c.x0[p]);
      pd.push_back(d[0][p]);
    }
  EXPECT_TRUE(surf.FitToDepths(px, pd, ShapeFromNormalsOptions()).ok);
  std::vector<double> err;
  for (size_t p = 0; p < c.x0.size(); ++p)
    if (c.interior[p])
      err.push_back(std::acos(std::clamp(
                        NormalFromK(c.x0[p], surf.K(c.x0[p])).dot(c.true_normal[p]), -1.0, 1.0)) *
                    180 / M_PI);
  std::sort(err.begin(), err.end());
  r.median_normal_deg = err[err.size() / 2];
  return r;
}

// Radii 0.25-1.5 m seen from 0.5 m: infinitesimal planarity is 6.6 degrees off here (see
// above); the chord between neighbours 2.5 cm apart keeps its length to (l / R)^2 / 24 = 4e-4.
// Solved on an even subset of 100 of the 625 points (the default), the rest interpolated.
TEST(IsometricRefine, StronglyBentSheetFromPlanesInEveryView) {
  const SheetCase c = Solve(1.0);
  const Refined r = Refine(c, IsometricRefineOptions());
  ASSERT_TRUE(r.summary.ok) << r.summary.message;
  EXPECT_EQ(r.summary.points, 625);
  EXPECT_LT(r.depth_error_percent, 0.5);
  EXPECT_LT(r.median_normal_deg, 1.5);
  EXPECT_LT(r.summary.final_rms, 1e-3);
  EXPECT_GT(r.summary.initial_rms, 10 * r.summary.final_rms);
}

TEST(IsometricRefine, ExactForARigidPlane) {
  const SheetCase c = Solve(1e6);
  const Refined r = Refine(c, IsometricRefineOptions());
  ASSERT_TRUE(r.summary.ok) << r.summary.message;
  EXPECT_LT(r.depth_error_percent, 0.05);
  EXPECT_LT(r.median_normal_deg, 0.1);
}

// Started from the true shape in the reference (the others planes), it does not wander off.
TEST(IsometricRefine, StartedAtTheTruthStaysThere) {
  const SheetCase c = Solve(1.0);
  const Refined r = Refine(c, IsometricRefineOptions(), {c.depth[0]});
  ASSERT_TRUE(r.summary.ok) << r.summary.message;
  EXPECT_LT(r.depth_error_percent, 0.5);
}

// A very strong pull toward the start keeps the start (here a fronto-parallel plane), and the
// consistency gate reports that no isometric shape was found: a plane is not one for these
// views. Without the pull the same start bends into the sheet.
TEST(IsometricRefine, AStrongStartPullKeepsTheStart) {
  const SheetCase c = Solve(1.0);
  IsometricRefineOptions o;
  o.start_pull = 1e3;
  std::vector<std::vector<double>> d;
  std::vector<bool> ok;
  std::vector<double> start(c.depth[0].size(), 1.0);  // a fronto-parallel plane
  const IsometricRefineSummary s = RefineIsometric(c.x, {start}, o, &d, &ok);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("no consistent isometric shape"), std::string::npos) << s.message;
  EXPECT_TRUE(d.empty());  // a failed refinement leaves no depths behind
  o.start_pull = 0;
  ASSERT_TRUE(RefineIsometric(c.x, {start}, o, &d, &ok).ok);
  double spread = 0;
  for (size_t p = 0; p < start.size(); ++p) spread = std::max(spread, std::abs(d[0][p] - 1.0));
  EXPECT_GT(spread, 0.02);  // without the pull the plane bends into the sheet
}

TEST(IsometricRefine, BadInputFailsWithAReason) {
  const SheetCase c = Solve(1.0);
  std::vector<std::vector<double>> d;
  std::vector<bool> ok;
  IsometricRefineSummary s = RefineIsometric({c.x[0]}, {}, IsometricRefineOptions(), &d, &ok);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("two keyframes"), std::string::npos) << s.message;
  std::vector<std::vector<Eigen::Vector2d>> bad = c.x;
  bad[2].pop_back();
  s = RefineIsometric(bad, {}, IsometricRefineOptions(), &d, &ok);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("same points"), std::string::npos) << s.message;
  std::vector<std::vector<Eigen::Vector2d>> few(c.x.size());
  for (size_t v = 0; v < c.x.size(); ++v) few[v].assign(c.x[v].begin(), c.x[v].begin() + 5);
  s = RefineIsometric(few, {}, IsometricRefineOptions(), &d, &ok);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("too few points"), std::string::npos) << s.message;
  std::vector<double> negative = c.depth[0];
  negative[3] = -1;
  s = RefineIsometric(c.x, {negative}, IsometricRefineOptions(), &d, &ok);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("positive"), std::string::npos) << s.message;
  IsometricRefineOptions o;
  o.neighbours = 1;
  s = RefineIsometric(c.x, {}, o, &d, &ok);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("neighbours"), std::string::npos) << s.message;
}

TEST(IsometricRefine, AnalyticJacobianMatchesCentralDifferences) {
  Rng rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    auto ray = [&] { return Eigen::Vector3d(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.5, 0.5), 1); };
    const Eigen::Vector3d yi = ray(), yj = ray(), ri = ray(), rj = ray();
    double s[4];
    for (double& v : s) v = rng.Uniform(-1, 1);
    double J[4];
    EdgeLogRatio(yi, yj, ri, rj, s, J);
    for (int k = 0; k < 4; ++k) {
      const double h = 1e-6;
      double sp[4], sm[4];
      std::copy(s, s + 4, sp);
      std::copy(s, s + 4, sm);
      sp[k] += h;
      sm[k] -= h;
      const double numeric =
          (EdgeLogRatio(yi, yj, ri, rj, sp, nullptr) - EdgeLogRatio(yi, yj, ri, rj, sm, nullptr)) /
          (2 * h);
      EXPECT_NEAR(J[k], numeric, 1e-6 * std::max(1.0, std::abs(numeric)))
          << "trial " << trial << " k " << k;
    }
    // A uniform scale of all four depths changes nothing (the residual is scale-free).
    double shifted[4];
    for (int k = 0; k < 4; ++k) shifted[k] = s[k] + 0.7;
    EXPECT_NEAR(EdgeLogRatio(yi, yj, ri, rj, shifted, nullptr),
                EdgeLogRatio(yi, yj, ri, rj, s, nullptr), 1e-12);
  }
}

TEST(IsometricRefine, NearestNeighbourEdgesAreUniqueAndCoverEveryPoint) {
  std::vector<Eigen::Vector2d> pts;
  Rng rng(3);
  for (int i = 0; i < 200; ++i) pts.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-1, 1));
  const auto edges = NearestNeighbourEdges(pts, 6);
  std::vector<int> degree(pts.size(), 0);
  for (size_t e = 0; e < edges.size(); ++e) {
    EXPECT_LT(edges[e].first, edges[e].second);
    if (e > 0) {
      EXPECT_NE(edges[e], edges[e - 1]);
    }
    ++degree[edges[e].first];
    ++degree[edges[e].second];
  }
  for (int d : degree) EXPECT_GE(d, 6);
  // Brute force: point 0's 6 nearest are all joined to it.
  std::vector<std::pair<double, int>> d;
  for (size_t j = 1; j < pts.size(); ++j)
    d.emplace_back((pts[j] - pts[0]).squaredNorm(), static_cast<int>(j));
  std::sort(d.begin(), d.end());
  for (int a = 0; a < 6; ++a)
    EXPECT_TRUE(std::binary_search(edges.begin(), edges.end(), std::make_pair(0, d[a].second)));
}

}  // namespace
}  // namespace sdslam
