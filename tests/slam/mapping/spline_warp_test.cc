// The spline warp against a known analytic map: values, first and second derivatives.
#include "slam/mapping/spline_warp.h"

#include <gtest/gtest.h>

#include "core/random.h"

namespace sdslam {
namespace {

// A smooth, non-affine image-to-image map with its derivatives in closed form.
struct Analytic {
  Eigen::Vector2d At(const Eigen::Vector2d& p) const {
    const double x = p.x(), y = p.y();
    return {x + 8 * std::sin(x / 90) + 0.02 * y + 1e-4 * x * y,
            y + 6 * std::cos(y / 70) + 0.03 * x};
  }
  Eigen::Matrix2d Jacobian(const Eigen::Vector2d& p) const {
    const double x = p.x(), y = p.y();
    Eigen::Matrix2d J;
    J << 1 + 8.0 / 90 * std::cos(x / 90) + 1e-4 * y, 0.02 + 1e-4 * x, 0.03,
        1 - 6.0 / 70 * std::sin(y / 70);
    return J;
  }
  void Second(const Eigen::Vector2d& p, Eigen::Vector2d* xx, Eigen::Vector2d* xy,
              Eigen::Vector2d* yy) const {
    *xx = {-8.0 / (90 * 90) * std::sin(p.x() / 90), 0};
    *xy = {1e-4, 0};
    *yy = {0, -6.0 / (70 * 70) * std::cos(p.y() / 70)};
  }
};

TEST(SplineWarp, ReproducesAnAnalyticMapAndItsDerivatives) {
  const Analytic f;
  Rng rng(1);
  std::vector<Eigen::Vector2d> src, dst;
  for (int i = 0; i < 400; ++i) {
    src.push_back({rng.Uniform(20, 620), rng.Uniform(20, 460)});
    dst.push_back(f.At(src.back()));
  }
  SplineWarp warp;
  WarpOptions o;
  o.grid = 12;
  o.smoothness = 1e-6;
  const WarpFitSummary s = warp.Fit(src, dst, o);
  ASSERT_TRUE(s.ok) << s.message;
  double worst = 0, worst_j = 0, worst_xx = 0, worst_yy = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d p(rng.Uniform(80, 560), rng.Uniform(80, 400));
    worst = std::max(worst, (warp.Apply(p) - f.At(p)).norm());
    worst_j = std::max(worst_j, (warp.Jacobian(p) - f.Jacobian(p)).cwiseAbs().maxCoeff());
    Eigen::Vector2d xx, xy, yy, txx, txy, tyy;
    warp.SecondDerivatives(p, &xx, &xy, &yy);
    f.Second(p, &txx, &txy, &tyy);
    worst_xx = std::max(worst_xx, (xx - txx).norm());
    worst_yy = std::max(worst_yy, (yy - tyy).norm());
  }
  EXPECT_LT(worst, 0.05);     // pixels
  EXPECT_LT(worst_j, 2e-3);   // of derivatives around 1
  EXPECT_LT(worst_xx, 2e-4);  // of second derivatives up to 1e-3
  EXPECT_LT(worst_yy, 2e-4);
}

TEST(SplineWarp, IsRobustToGrossOutliers) {
  const Analytic f;
  Rng rng(2);
  std::vector<Eigen::Vector2d> src, dst;
  for (int i = 0; i < 400; ++i) {
    src.push_back({rng.Uniform(20, 620), rng.Uniform(20, 460)});
    dst.push_back(f.At(src.back()));
    if (i % 10 == 0) dst.back() += Eigen::Vector2d(rng.Uniform(20, 50), rng.Uniform(-50, -20));
  }
  SplineWarp warp;
  WarpOptions o;
  o.grid = 12;
  o.smoothness = 1e-6;
  const WarpFitSummary s = warp.Fit(src, dst, o);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_GE(s.inliers, 355);
  EXPECT_LE(s.inliers, 365);
  double worst = 0;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d p(rng.Uniform(80, 560), rng.Uniform(80, 400));
    worst = std::max(worst, (warp.Apply(p) - f.At(p)).norm());
  }
  EXPECT_LT(worst, 0.3);
}

TEST(SplineWarp, TooFewPointsFail) {
  SplineWarp warp;
  const WarpFitSummary s = warp.Fit({{0, 0}, {1, 1}}, {{0, 0}, {1, 1}}, WarpOptions());
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("too few correspondences"), std::string::npos);
  EXPECT_FALSE(warp.fitted());
}

}  // namespace
}  // namespace sdslam
