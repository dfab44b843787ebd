// A specialised Levenberg-Marquardt for the deformable-tracking problem (the fast path) uses
// this: the normal equations of the nodes are banded (a grid couples only nearby nodes), and
// the 6 pose unknowns, coupled to every node, form a border eliminated by a Schur complement.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace sdslam {

// The lower band of a symmetric n x n matrix, stored by rows: row i's entries (i, i - band .. i)
// are contiguous, so the dot products of a Cholesky factorisation run over contiguous memory.
struct BandMatrix {
  int n = 0, band = 0;
  Eigen::MatrixXd data;  // (band + 1) x n, column i = row i of the band
  void Resize(int size, int half_width) {
    n = size;
    band = half_width;
    data.setZero(band + 1, n);
  }
  double& Lower(int i, int j) { return data(band - (i - j), i); }  // i >= j, i - j <= band
  double Lower(int i, int j) const { return data(band - (i - j), i); }
  const double* Row(int i, int j0) const {
    return &data(band - (i - j0), i);
  }  // (i, j0), (i, j0 + 1), ...
  double* Row(int i, int j0) { return &data(band - (i - j0), i); }
};

// How the banded system is factorised and solved. kRightLooking (the default since session
// 39): the factorisation two columns at a time, each row's update one contiguous pass that runs
// in vector lanes, and the border eliminated with one back substitution. kByRows (until session
// 38): each entry of the factor one dot product (Cholesky-Banachiewicz), and seven right-hand
// sides through both sweeps. The same system solved, rounded differently: about 3x the time
// for kByRows (bench_sft). It is kept so that the tables made with it reproduce, and to measure
// how much a run depends on rounding alone.
enum class BandedFactorisation { kRightLooking, kByRows };
const char* BandedFactorisationName(BandedFactorisation f);  // right-looking | by-rows
bool ParseBandedFactorisation(const std::string& s, BandedFactorisation* out);

// A = L L^T in place (A's band overwritten by L's), `inv_diag` the inverses of L's diagonal.
// Returns false when A is not positive definite.
bool BandedCholesky(BandMatrix* A, std::vector<double>* inv_diag,
                    BandedFactorisation f = BandedFactorisation::kRightLooking);

// Solves [A B; B^T C] [x; y] = [a; c] for SPD A (banded), B (n x 6), C (6 x 6). Returns false
// when A or the Schur complement is not positive definite.
bool SolveBandedWithBorder(BandMatrix A, const Eigen::MatrixXd& B,
                           const Eigen::Matrix<double, 6, 6>& C, const Eigen::VectorXd& a,
                           const Eigen::Matrix<double, 6, 1>& c, Eigen::VectorXd* x,
                           Eigen::Matrix<double, 6, 1>* y);
// The same with A factorised in place (overwritten by its Cholesky factor): no copy of the band.
bool SolveBandedWithBorderInPlace(BandMatrix* A, const Eigen::MatrixXd& B,
                                  const Eigen::Matrix<double, 6, 6>& C, const Eigen::VectorXd& a,
                                  const Eigen::Matrix<double, 6, 1>& c, Eigen::VectorXd* x,
                                  Eigen::Matrix<double, 6, 1>* y,
                                  BandedFactorisation f = BandedFactorisation::kRightLooking);

}  // namespace sdslam
