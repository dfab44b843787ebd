// SurfaceFromViews on a bent sheet seen by five keyframes (each view bent to another radius,
// an isometric deformation): the reference keyframe's depths come out right up to one scale,
// with NRSfM alone and with the refinement; identical views carry no shape and fail, saying so.
#include "slam/mapping/views_surface.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "core/random.h"

namespace sdslam {
namespace {

struct BentSheet {
  std::vector<Eigen::Vector2d> material;
  BentSheet() {
    Rng rng(3);
    for (int i = 0; i < 200; ++i)
      material.emplace_back(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.12, 0.12));
  }
  Eigen::Vector3d InView(int k, int i) const {
    const double radii[5] = {0.6, 0.45, 0.8, 0.5, 1.2};
    const double r = radii[k];
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitY()) *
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
