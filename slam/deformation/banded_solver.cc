#include "slam/deformation/banded_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/clones.h"
#include "core/enum_names.h"

namespace sdslam {

namespace {

// Row by row (Cholesky-Banachiewicz): L(i, j) = (A(i, j) - L(i, :j) . L(j, :j)) / L(j, j).
SDSLAM_CLONES bool CholeskyByRows(BandMatrix* A, std::vector<double>* inv_diag) {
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

// Right-looking, two columns at a time: columns j and j + 1 are finished (j + 1 first less
// column j's share), then their rank-2 update is subtracted from the rows below, each row's
// entries (i, j + 2 .. i) in one contiguous pass. The update needs no reduction, so it runs in
// vector lanes as written; the dot products of the row-by-row form (L(i, j) from
// L(i, :j) . L(j, :j)) do not: bench_sft's banded_cholesky, 2.6-3.7x faster on the 14 x 14
// template's band (docs/deformation.md).
SDSLAM_CLONES bool CholeskyRightLooking(BandMatrix* A, std::vector<double>* inv_diag) {
  const int n = A->n, w = A->band;
  inv_diag->resize(n);
  double* inv = inv_diag->data();
  std::vector<double> buffer(2 * (w + 1));
  double* t = buffer.data();          // t[q] = L(j + 1 + q, j), q < m
  double* u = buffer.data() + w + 1;  // u[q] = L(j + 2 + q, j + 1), q < m2
  auto finish = [&](int j) {          // the diagonal entry, once every earlier column is subtracted
    double& d = A->Lower(j, j);
    if (!(d > 0)) return false;
    d = std::sqrt(d);
    inv[j] = 1.0 / d;
    return true;
  };
  int j = 0;
  for (; j + 1 < n; j += 2) {
    if (!finish(j)) return false;
    const int m = std::min(w, n - 1 - j);  // column j: rows j + 1 .. j + m
    for (int q = 0; q < m; ++q) {
      double& a = A->Lower(j + 1 + q, j);
      a *= inv[j];
      t[q] = a;
    }
    if (m > 0) A->Lower(j + 1, j + 1) -= t[0] * t[0];  // band 0: no coupling
    if (!finish(j + 1)) return false;
    const int m2 = std::min(w, n - 2 - j);  // column j + 1: rows j + 2 .. j + 1 + m2
    for (int q = 0; q < m2; ++q) {
      double& a = A->Lower(j + 2 + q, j + 1);
      if (q + 1 < m) a -= t[q + 1] * t[0];  // row j + 2 + q reaches column j
      a *= inv[j + 1];
      u[q] = a;
    }
    // Rows j + 2 + q (q < m2; column j reaches those with q + 1 < m), entries j + 2 .. the row.
    for (int q = 0; q < m2; ++q) {
      double* row = A->Row(j + 2 + q, j + 2);
      const double lu = u[q];
      if (q + 1 < m) {
        const double lt = t[q + 1];
        const double* tt = t + 1;
#pragma omp simd
        for (int p = 0; p <= q; ++p) row[p] = (row[p] - lt * tt[p]) - lu * u[p];
      } else {
#pragma omp simd
        for (int p = 0; p <= q; ++p) row[p] -= lu * u[p];
      }
    }
  }
  return j == n || finish(j);  // an odd size's last column, updated by all before it
}

// L Y = R in place for the M right-hand sides of R (row-major, n x M): the sweep reads rows of
// the band, which are contiguous. Inlined into each caller's clones.
template <int M>
__attribute__((always_inline)) inline void ForwardRows(const BandMatrix& L, const double* inv,
                                                       double* R) {
  const int n = L.n, w = L.band;
  for (int i = 0; i < n; ++i) {
    const int k0 = std::max(0, i - w);
    const double* l = L.Row(i, k0);
    double acc[M];
    for (int c = 0; c < M; ++c) acc[c] = R[i * M + c];
    for (int k = k0; k < i; ++k) {
      const double lk = l[k - k0];
      const double* y = R + k * M;
#pragma omp simd
      for (int c = 0; c < M; ++c) acc[c] -= lk * y[c];
    }
    for (int c = 0; c < M; ++c) R[i * M + c] = acc[c] * inv[i];
  }
}

// The right-looking solve's forward sweep: 8 right-hand sides, a row of R one pair of 4-lane
// vectors.
SDSLAM_CLONES void BandedForwardRows8(const BandMatrix& L, const double* inv, double* R) {
  ForwardRows<8>(L, inv, R);
}

// kByRows' solve: L L^T X = R in place for the 7 right-hand sides of R (row-major, n x 7).
SDSLAM_CLONES void BandedSolveRows7(const BandMatrix& L, const double* inv, double* R) {
  constexpr int m = 7;
  const int n = L.n, w = L.band;
  ForwardRows<m>(L, inv, R);          // L Y = R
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

// L^T x = v in place: column by column of L^T, which is row by row of L.
SDSLAM_CLONES void BandedBackward(const BandMatrix& L, const double* inv, double* v) {
  const int n = L.n, w = L.band;
  for (int i = n - 1; i >= 0; --i) {
    const int k0 = std::max(0, i - w);
    const double* l = L.Row(i, k0);
    const double xi = v[i] * inv[i];
    v[i] = xi;
    double* vk = v + k0;
#pragma omp simd
    for (int k = 0; k < i - k0; ++k) vk[k] -= l[k] * xi;
  }
}

// kByRows' bordered solve: A^-1 [B a] through both sweeps, then the Schur complement.
bool SolveByRows(BandMatrix* A, const std::vector<double>& inv, const Eigen::MatrixXd& B,
                 const Eigen::Matrix<double, 6, 6>& C, const Eigen::VectorXd& a,
                 const Eigen::Matrix<double, 6, 1>& c, Eigen::VectorXd* x,
                 Eigen::Matrix<double, 6, 1>* y) {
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

}  // namespace

const char* BandedFactorisationName(BandedFactorisation f) {
  return f == BandedFactorisation::kByRows ? "by-rows" : "right-looking";
}

bool ParseBandedFactorisation(const std::string& s, BandedFactorisation* out) {
  return ParseByName(s, {BandedFactorisation::kRightLooking, BandedFactorisation::kByRows},
                     BandedFactorisationName, out);
}

bool BandedCholesky(BandMatrix* A, std::vector<double>* inv_diag, BandedFactorisation f) {
  return f == BandedFactorisation::kByRows ? CholeskyByRows(A, inv_diag)
                                           : CholeskyRightLooking(A, inv_diag);
}

bool SolveBandedWithBorder(BandMatrix A, const Eigen::MatrixXd& B,
                           const Eigen::Matrix<double, 6, 6>& C, const Eigen::VectorXd& a,
                           const Eigen::Matrix<double, 6, 1>& c, Eigen::VectorXd* x,
                           Eigen::Matrix<double, 6, 1>* y) {
  return SolveBandedWithBorderInPlace(&A, B, C, a, c, x, y);
}

bool SolveBandedWithBorderInPlace(BandMatrix* A, const Eigen::MatrixXd& B,
                                  const Eigen::Matrix<double, 6, 6>& C, const Eigen::VectorXd& a,
                                  const Eigen::Matrix<double, 6, 1>& c, Eigen::VectorXd* x,
                                  Eigen::Matrix<double, 6, 1>* y, BandedFactorisation f) {
  std::vector<double> inv;
  if (!BandedCholesky(A, &inv, f)) return false;
  if (f == BandedFactorisation::kByRows) return SolveByRows(A, inv, B, C, a, c, x, y);
  // With A = L L^T, the border eliminated through L: W = L^-1 B and w = L^-1 a in one forward
  // sweep (columns 0-5 and 6; 7 pads the row to 8), the Schur complement C - W^T W, and x from
  // one backward sweep, L^-T (w - W y): a back substitution of one right-hand side, not seven.
  const int n = A->n;
  Eigen::Matrix<double, Eigen::Dynamic, 8, Eigen::RowMajor> R(n, 8);
  R.leftCols<6>() = B;
  R.col(6) = a;
  R.col(7).setZero();
  BandedForwardRows8(*A, inv.data(), R.data());
  const auto W = R.leftCols<6>();
  const Eigen::Matrix<double, 6, 6> S = C - W.transpose() * W;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(S);
  if (llt.info() != Eigen::Success) return false;
  *y = llt.solve(c - W.transpose() * R.col(6));
  *x = R.col(6) - W * (*y);
  BandedBackward(*A, inv.data(), x->data());
  return true;
}

}  // namespace sdslam
