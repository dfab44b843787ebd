// The banded Cholesky (both factorisations) with a Schur-eliminated border against a dense
// solve of the same bordered system, and its factor against the matrix.
#include "slam/deformation/banded_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/random.h"

namespace sdslam {
namespace {

TEST(BandedSolver, MatchesADenseSolveOfTheBorderedSystem) {
  Rng rng(3);
  // Sizes odd and even, bands 0-9, the 14 x 14 template's (588 unknowns, half-width 47) and
  // a band wider than the matrix.
  const int sizes[][2] = {{588, 47}, {301, 50}, {7, 12}, {1, 0}, {9, 0}};
  for (int trial = 0; trial < 25; ++trial) {
    const int n = trial < 20 ? 10 + 7 * trial : sizes[trial - 20][0];
    const int band = trial < 20 ? trial % 10 : sizes[trial - 20][1];
    // A random banded SPD block: a banded factor L, A = L L^T + I.
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = std::max(0, i - band / 2); j <= i; ++j) L(i, j) = rng.Uniform(-1, 1);
    const Eigen::MatrixXd A = L * L.transpose() + Eigen::MatrixXd::Identity(n, n);
    Eigen::MatrixXd B(n, 6);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 6; ++k) B(i, k) = rng.Uniform(-0.3, 0.3);
    Eigen::Matrix<double, 6, 6> C =
        10 * Eigen::Matrix<double, 6, 6>::Identity() + B.transpose() * A.inverse() * B;
    Eigen::VectorXd a(n);
    Eigen::Matrix<double, 6, 1> c;
    for (int i = 0; i < n; ++i) a[i] = rng.Uniform(-1, 1);
    for (int k = 0; k < 6; ++k) c[k] = rng.Uniform(-1, 1);
    BandMatrix band_a;
    band_a.Resize(n, band);
    for (int i = 0; i < n; ++i)
      for (int j = std::max(0, i - band); j <= i; ++j) band_a.Lower(i, j) = A(i, j);
    Eigen::MatrixXd M(n + 6, n + 6);
    M << A, B, B.transpose(), C;
    Eigen::VectorXd rhs(n + 6);
    rhs << a, c;
    const Eigen::VectorXd z = M.ldlt().solve(rhs);
    for (BandedFactorisation f :
         {BandedFactorisation::kRightLooking, BandedFactorisation::kByRows}) {
      BandMatrix work = band_a;
      Eigen::VectorXd x;
      Eigen::Matrix<double, 6, 1> y;
      ASSERT_TRUE(SolveBandedWithBorderInPlace(&work, B, C, a, c, &x, &y, f)) << trial;
      EXPECT_LT((x - z.head(n)).norm(), 1e-9 * (1 + z.norm())) << trial;
      EXPECT_LT((y - z.tail(6)).norm(), 1e-9 * (1 + z.norm())) << trial;
      // The factor itself: L L^T = A over the band.
      BandMatrix factor = band_a;
      std::vector<double> inv;
      ASSERT_TRUE(BandedCholesky(&factor, &inv, f)) << trial;
      Eigen::MatrixXd Lf = Eigen::MatrixXd::Zero(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = std::max(0, i - band); j <= i; ++j) Lf(i, j) = factor.Lower(i, j);
      EXPECT_LT((Lf * Lf.transpose() - A).cwiseAbs().maxCoeff(), 1e-10 * A.cwiseAbs().maxCoeff())
          << trial << " " << BandedFactorisationName(f);
    }
  }
}

TEST(BandedSolver, RejectsAMatrixThatIsNotPositiveDefinite) {
  for (int bad = 0; bad < 5; ++bad)  // each position: the first, odd and even columns, the last
    for (BandedFactorisation f :
         {BandedFactorisation::kRightLooking, BandedFactorisation::kByRows}) {
      BandMatrix A;
      A.Resize(5, 1);
      for (int i = 0; i < 5; ++i) A.Lower(i, i) = i == bad ? -1 : 2;
      Eigen::VectorXd x;
      Eigen::Matrix<double, 6, 1> y;
      EXPECT_FALSE(SolveBandedWithBorderInPlace(
          &A, Eigen::MatrixXd::Zero(5, 6), Eigen::Matrix<double, 6, 6>::Identity(),
          Eigen::VectorXd::Ones(5), Eigen::Matrix<double, 6, 1>::Ones(), &x, &y, f))
          << bad << " " << BandedFactorisationName(f);
    }
}

}  // namespace
}  // namespace sdslam
