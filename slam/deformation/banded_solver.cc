#include "slam/deformation/banded_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace sdslam {

namespace {

// In-place banded Cholesky, A = L L^T with L in the band.
double Dot(const double* a, const double* b, int len) {
  double s = 0;
#pragma omp simd reduction(+ : s)
  for (int k = 0; k < len; ++k) s += a[k] * b[k];
  return s;
}

// Row by row (Cholesky-Banachiewicz): L(i, j) = (A(i, j) - L(i, :j) . L(j, :j)) / L(j, j).
bool BandedCholesky(BandMatrix* A) {
  const int n = A->n, w = A->band;
  for (int i = 0; i < n; ++i) {
    const int j0 = std::max(0, i - w);
    for (int j = j0; j < i; ++j) {
      const int k0 = std::max(j0, j - w);
      const double s = A->Lower(i, j) - Dot(A->Row(i, k0), A->Row(j, k0), j - k0);
      A->Lower(i, j) = s / A->Lower(j, j);
    }
    const double d = A->Lower(i, i) - Dot(A->Row(i, j0), A->Row(i, j0), i - j0);
    if (!(d > 0)) return false;
    A->Lower(i, i) = std::sqrt(d);
  }
  return true;
}

void BandedSolve(const BandMatrix& L, double* b) {
  const int n = L.n, w = L.band;
  for (int i = 0; i < n; ++i) {
    const int k0 = std::max(0, i - w);
    b[i] = (b[i] - Dot(L.Row(i, k0), b + k0, i - k0)) / L.Lower(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k <= std::min(n - 1, i + w); ++k) s -= L.Lower(k, i) * b[k];
    b[i] = s / L.Lower(i, i);
  }
}

}  // namespace

bool SolveBandedWithBorder(BandMatrix A, const Eigen::MatrixXd& B,
                           const Eigen::Matrix<double, 6, 6>& C, const Eigen::VectorXd& a,
                           const Eigen::Matrix<double, 6, 1>& c, Eigen::VectorXd* x,
                           Eigen::Matrix<double, 6, 1>* y) {
  if (!BandedCholesky(&A)) return false;
  Eigen::MatrixXd Z = B;  // A^-1 B
  for (int k = 0; k < 6; ++k) BandedSolve(A, Z.col(k).data());
  Eigen::VectorXd z = a;  // A^-1 a
  BandedSolve(A, z.data());
  const Eigen::Matrix<double, 6, 6> S = C - B.transpose() * Z;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(S);
  if (llt.info() != Eigen::Success) return false;
  *y = llt.solve(c - B.transpose() * z);
  *x = z - Z * (*y);
  return true;
}

}  // namespace sdslam
