#include "slam/deformation/banded_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/clones.h"

namespace sdslam {

namespace {

// Row by row (Cholesky-Banachiewicz): L(i, j) = (A(i, j) - L(i, :j) . L(j, :j)) / L(j, j).
SDSLAM_CLONES bool BandedCholesky(BandMatrix* A, std::vector<double>* inv_diag) {
  const int n = A->n, w = A->band;
  inv_diag->resize(n);
  double* inv = inv_diag->data();
  for (int i = 0; i < n; ++i) {
    const int j0 = std::max(0, i - w);
    double* li = A->Row(i, j0);  // L(i, j0..i)
    for (int j = j0; j < i; ++j) {
      const int k0 = std::max(j0, j - w);
      const double* lj = A->Row(j, k0);
      const double* lik = li + (k0 - j0);
      double s = 0;
#pragma omp simd reduction(+ : s)
      for (int k = 0; k < j - k0; ++k) s += lik[k] * lj[k];
      li[j - j0] = (li[j - j0] - s) * inv[j];
    }
    double s = 0;
#pragma omp simd reduction(+ : s)
    for (int k = 0; k < i - j0; ++k) s += li[k] * li[k];
    const double d = li[i - j0] - s;
    if (!(d > 0)) return false;
    li[i - j0] = std::sqrt(d);
    inv[i] = 1.0 / li[i - j0];
  }
  return true;
}

// Solves L L^T X = R in place for the m right-hand sides of R (row-major, n x m): both
// sweeps read rows of the band, which are contiguous.
SDSLAM_CLONES void BandedSolveRows7(const BandMatrix& L, const double* inv, double* R) {
  constexpr int m = 7;
  const int n = L.n, w = L.band;
  for (int i = 0; i < n; ++i) {  // L Y = R
    const int k0 = std::max(0, i - w);
    const double* l = L.Row(i, k0);
    double acc[m];
    for (int c = 0; c < m; ++c) acc[c] = R[i * m + c];
    for (int k = k0; k < i; ++k) {
      const double lk = l[k - k0];
      const double* y = R + k * m;
#pragma omp simd
      for (int c = 0; c < m; ++c) acc[c] -= lk * y[c];
    }
    for (int c = 0; c < m; ++c) R[i * m + c] = acc[c] * inv[i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T X = Y, column by column of L^T = row by row of L
    const int k0 = std::max(0, i - w);
    const double* l = L.Row(i, k0);
    double* x = R + i * m;
    for (int c = 0; c < m; ++c) x[c] *= inv[i];
    for (int k = k0; k < i; ++k) {
      const double lk = l[k - k0];
      double* y = R + k * m;
#pragma omp simd
      for (int c = 0; c < m; ++c) y[c] -= lk * x[c];
    }
  }
}

}  // namespace

bool SolveBandedWithBorder(BandMatrix A, const Eigen::MatrixXd& B,
                           const Eigen::Matrix<double, 6, 6>& C, const Eigen::VectorXd& a,
                           const Eigen::Matrix<double, 6, 1>& c, Eigen::VectorXd* x,
                           Eigen::Matrix<double, 6, 1>* y) {
  return SolveBandedWithBorderInPlace(&A, B, C, a, c, x, y);
}

bool SolveBandedWithBorderInPlace(BandMatrix* A, const Eigen::MatrixXd& B,
                                  const Eigen::Matrix<double, 6, 6>& C, const Eigen::VectorXd& a,
                                  const Eigen::Matrix<double, 6, 1>& c, Eigen::VectorXd* x,
                                  Eigen::Matrix<double, 6, 1>* y) {
  std::vector<double> inv;
  if (!BandedCholesky(A, &inv)) return false;
  // A^-1 [B a] in one pass over the factor: 7 right-hand sides, row-major.
  const int n = A->n;
  Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> R(n, 7);
  R.leftCols<6>() = B;
  R.col(6) = a;
  BandedSolveRows7(*A, inv.data(), R.data());
  const Eigen::MatrixXd Z = R.leftCols<6>();
  const Eigen::VectorXd z = R.col(6);
  const Eigen::Matrix<double, 6, 6> S = C - B.transpose() * Z;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(S);
  if (llt.info() != Eigen::Success) return false;
  *y = llt.solve(c - B.transpose() * z);
  *x = z - Z * (*y);
  return true;
}

}  // namespace sdslam
