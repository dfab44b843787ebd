// The bicubic B-spline basis: a partition of unity with derivatives that sum to zero, exact
// derivatives against differences, and a bending energy that is zero on affine fields only.
#include "slam/mapping/bspline_grid.h"

#include <gtest/gtest.h>

#include "core/random.h"

namespace sdslam {
namespace {

double Eval(const CubicBSplineGrid& g, const Eigen::VectorXd& c, const Eigen::Vector2d& x,
            int row) {
  double w[6][16];
  int idx[16];
  g.Basis(x, 2, w, idx);
  double v = 0;
  for (int k = 0; k < 16; ++k) v += w[row][k] * c[idx[k]];
  return v;
}

TEST(CubicBSplineGrid, PartitionOfUnityAndExactDerivatives) {
  const CubicBSplineGrid g(Eigen::Vector2d(-1, -0.5), 2.0, 5);
  EXPECT_EQ(g.side(), 8);
  EXPECT_NEAR(g.cell_size(), 0.4, 1e-5);
  Rng rng(1);
  Eigen::VectorXd c(g.num_controls());
  for (int i = 0; i < c.size(); ++i) c[i] = rng.Uniform(-1, 1);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector2d x(rng.Uniform(-0.99, 0.99), rng.Uniform(-0.49, 1.49));
    double w[6][16];
    int idx[16];
    g.Basis(x, 2, w, idx);
    double sum[6] = {0, 0, 0, 0, 0, 0};
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 16; ++k) sum[r] += w[r][k];
    EXPECT_NEAR(sum[0], 1, 1e-12);
    for (int r = 1; r < 6; ++r) EXPECT_NEAR(sum[r], 0, 1e-9) << r;
    const double h = 1e-5;
    const Eigen::Vector2d ex(h, 0), ey(0, h);
    EXPECT_NEAR(Eval(g, c, x, 1), (Eval(g, c, x + ex, 0) - Eval(g, c, x - ex, 0)) / (2 * h), 1e-6);
    EXPECT_NEAR(Eval(g, c, x, 2), (Eval(g, c, x + ey, 0) - Eval(g, c, x - ey, 0)) / (2 * h), 1e-6);
    EXPECT_NEAR(Eval(g, c, x, 3), (Eval(g, c, x + ex, 1) - Eval(g, c, x - ex, 1)) / (2 * h), 1e-5);
    EXPECT_NEAR(Eval(g, c, x, 4), (Eval(g, c, x + ey, 1) - Eval(g, c, x - ey, 1)) / (2 * h), 1e-5);
    EXPECT_NEAR(Eval(g, c, x, 5), (Eval(g, c, x + ey, 2) - Eval(g, c, x - ey, 2)) / (2 * h), 1e-5);
  }
}

TEST(CubicBSplineGrid, BendingEnergyIsZeroOnAffineFieldsOnly) {
  const CubicBSplineGrid g(Eigen::Vector2d(0, 0), 1.0, 4);
  const Eigen::MatrixXd E = g.BendingEnergy();
  ASSERT_EQ(E.rows(), g.num_controls());
  EXPECT_LT((E - E.transpose()).cwiseAbs().maxCoeff(), 1e-9 * E.cwiseAbs().maxCoeff());
  // Controls of an affine field (uniform B-splines reproduce linear functions from linear
  // control values), and of a quadratic one.
  Eigen::VectorXd affine(g.num_controls()), quadratic(g.num_controls());
  for (int j = 0; j < g.side(); ++j)
    for (int i = 0; i < g.side(); ++i) {
      affine[j * g.side() + i] = 0.3 + 2 * i - 1.5 * j;
      quadratic[j * g.side() + i] = 0.1 * i * i;
    }
  EXPECT_NEAR(affine.dot(E * affine), 0, 1e-8 * quadratic.dot(E * quadratic));
  EXPECT_GT(quadratic.dot(E * quadratic), 1e-6);
  CubicBSplineGrid covering;
  EXPECT_TRUE(CubicBSplineGrid::Covering({{0, 0}, {2, 1}}, 4, &covering));
  EXPECT_GE(covering.extent(), 2.0);
  EXPECT_FALSE(CubicBSplineGrid::Covering({{1, 1}, {1, 1}}, 4, &covering)) << "no area";
}

}  // namespace
}  // namespace sdslam
