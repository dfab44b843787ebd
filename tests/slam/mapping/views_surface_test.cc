// SurfaceFromViews on a bent sheet seen by five keyframes (each view bent to another radius,
// an isometric deformation): the reference keyframe's depths come out right up to one scale,
// with NRSfM alone and with the refinement; identical views carry no shape and fail, saying so.
#include "slam/mapping/views_surface.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/random.h"

namespace sdslam {
namespace {

struct BentSheet {
  std::vector<Eigen::Vector2d> material;
  double tilt = 0;  // of the whole sheet about the camera's y axis, rad
  double r0 = 0.6;  // the reference view's bending radius
  BentSheet() {
    Rng rng(3);
    for (int i = 0; i < 200; ++i)
      material.emplace_back(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.12, 0.12));
  }
  Eigen::Vector3d InView(int k, int i) const {
    const double radii[5] = {r0, 0.45, 0.8, 0.5, 1.2};
    const double r = radii[k];
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(tilt + 0.05 * k, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(-0.04 * k, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector2d q = material[i];
    return R * Eigen::Vector3d(r * std::sin(q.x() / r), q.y(), r * (1 - std::cos(q.x() / r))) +
           Eigen::Vector3d(0.01 * k, -0.005 * k, 0.5);
  }
  Eigen::Vector2d Seen(int k, int i) const {
    const Eigen::Vector3d p = InView(k, i);
    return p.head<2>() / p.z();
  }
};

TEST(ViewsSurface, DepthsOfABentSheetUpToOneScale) {
  const BentSheet s;
  std::vector<Eigen::Vector2d> x0;
  std::vector<std::vector<Eigen::Vector2d>> views(4);
  for (int i = 0; i < 200; ++i) {
    x0.push_back(s.Seen(0, i));
    for (int k = 1; k <= 4; ++k) views[k - 1].push_back(s.Seen(k, i));
  }
  for (const bool refine : {false, true}) {
    SCOPED_TRACE(refine ? "with the refinement" : "NRSfM alone");
    ViewsSurfaceOptions o;
    o.refine = refine;
    ViewsSurface out;
    ASSERT_TRUE(SurfaceFromViews(x0, views, 500, o, &out)) << out.message;
    if (!refine) {
      EXPECT_FALSE(out.refined);
    }
    EXPECT_GT(out.used_points, 150);
    // One scale (median ratio), then every depth within 2 % of the truth.
    std::vector<double> ratio;
    for (int i = 0; i < 200; ++i) ratio.push_back(s.InView(0, i).z() / out.surface.Depth(x0[i]));
    std::nth_element(ratio.begin(), ratio.begin() + 100, ratio.end());
    const double scale = ratio[100];
    double worst = 0, sq = 0;
    for (int i = 0; i < 200; ++i) {
      const double e = scale * out.surface.Depth(x0[i]) / s.InView(0, i).z() - 1;
      worst = std::max(worst, std::abs(e));
      sq += e * e;
    }
    const double rms = std::sqrt(sq / 200);
    std::printf("  %s: depth error RMS %.4f, worst %.4f\n", refine ? "refined" : "NRSfM", rms,
                worst);
    EXPECT_LT(rms, refine ? 0.002 : 0.015);   // measured 0.0003 and 0.0101
    EXPECT_LT(worst, refine ? 0.005 : 0.05);  // measured 0.0011 and 0.036
  }
}

// Reference depths against the truth after one scale (median ratio): RMS relative error.
double DepthRms(const BentSheet& s, const std::vector<Eigen::Vector2d>& x0, const DepthSurface& d) {
  std::vector<double> ratio;
  for (size_t i = 0; i < x0.size(); ++i) ratio.push_back(s.InView(0, i).z() / d.Depth(x0[i]));
  std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
  const double scale = ratio[ratio.size() / 2];
  double sq = 0;
  for (size_t i = 0; i < x0.size(); ++i) {
    const double e = scale * d.Depth(x0[i]) / s.InView(0, i).z() - 1;
    sq += e * e;
  }
  return std::sqrt(sq / x0.size());
}

void Views(const BentSheet& s, std::vector<Eigen::Vector2d>* x0,
           std::vector<std::vector<Eigen::Vector2d>>* views) {
  views->assign(4, {});
  for (int i = 0; i < 200; ++i) {
    x0->push_back(s.Seen(0, i));
    for (int k = 1; k <= 4; ++k) (*views)[k - 1].push_back(s.Seen(k, i));
  }
}

// Without NRSfM's surface as a start, the fronto-parallel planes end in a wrong minimum of the
// refinement on this sheet (1.7 % depth error, measured); from the tilted planes one start
// reaches the truth and is kept for its lower edge residual.
TEST(ViewsSurface, TiltedPlaneStartsLeaveTheFrontoParallelMinimum) {
  const BentSheet s;
  std::vector<Eigen::Vector2d> x0;
  std::vector<std::vector<Eigen::Vector2d>> views;
  Views(s, &x0, &views);
  ViewsSurfaceOptions o;
  o.refine_from_nrsfm = false;
  o.refine_tilt_starts = 0;
  ViewsSurface planes, tilted;
  ASSERT_TRUE(SurfaceFromViews(x0, views, 500, o, &planes)) << planes.message;
  o.refine_tilt_starts = 4;
  ASSERT_TRUE(SurfaceFromViews(x0, views, 500, o, &tilted)) << tilted.message;
  const double e_planes = DepthRms(s, x0, planes.surface),
               e_tilted = DepthRms(s, x0, tilted.surface);
  std::printf("  depth error RMS: planes %.4f, with tilted starts %.4f (start %d)\n", e_planes,
              e_tilted, tilted.refine_start);
  EXPECT_EQ(planes.refine_start, 0);
  EXPECT_GE(tilted.refine_start, 2);
  EXPECT_LT(tilted.iso.final_rms, planes.iso.final_rms);
  EXPECT_GT(e_planes, 0.01);   // measured 0.0171: the case needs the tilted starts
  EXPECT_LT(e_tilted, 0.002);  // measured 0.0003
}

// A strongly tilted, strongly bent sheet with little motion between the views: a tilted start
// finds a steeply receding shape that keeps the edges better than the truth (measured: depth
// error 143x with 60 iterations). Its depth spread exceeds the limit, so it is not kept.
TEST(ViewsSurface, ADegenerateRecedingShapeIsNotKept) {
  BentSheet s;
  s.tilt = 0.9;
  s.r0 = 0.25;
  std::vector<Eigen::Vector2d> x0;
  std::vector<std::vector<Eigen::Vector2d>> views;
  Views(s, &x0, &views);
  ViewsSurfaceOptions o;
  o.refine_from_nrsfm = false;
  o.iso.iterations = 60;
  ViewsSurface out;
  ASSERT_TRUE(SurfaceFromViews(x0, views, 500, o, &out)) << out.message;
  std::vector<double> d;
  for (const auto& x : x0) d.push_back(out.surface.Depth(x));
  std::sort(d.begin(), d.end());
  const double spread = d[189] / d[10];
  std::printf("  kept start %d, depth spread %.2f, depth error RMS %.3f\n", out.refine_start,
              spread, DepthRms(s, x0, out.surface));
  EXPECT_LE(spread, o.refine_tilt_max_spread);
  EXPECT_LT(DepthRms(s, x0, out.surface), 1.0);  // measured 0.25 (143 without the limit)
}

TEST(ViewsSurface, IdenticalViewsCarryNoShape) {
  const BentSheet s;
  std::vector<Eigen::Vector2d> x0;
  for (int i = 0; i < 200; ++i) x0.push_back(s.Seen(0, i));
  ViewsSurface out;
  EXPECT_FALSE(SurfaceFromViews(x0, {x0, x0}, 500, ViewsSurfaceOptions(), &out));
  EXPECT_FALSE(out.message.empty());
}

}  // namespace
}  // namespace sdslam
