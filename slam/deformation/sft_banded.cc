// The banded fast path of the deformable optimisation (sft_problem.h).
#include <algorithm>
#include <cmath>

#include "slam/deformation/banded_solver.h"
#include "slam/deformation/energies.h"
#include "slam/deformation/sft_problem.h"

namespace sdslam {

namespace {

// The banded fast path: Levenberg-Marquardt with the Gauss-Newton normal equations (robust
// terms by their first-order weight, as Ceres does without its curvature correction).
class BandedProblem {
 public:
  static constexpr size_t kNarrowBlocks = 4;
  // `narrow`: the band is set by the terms of at most `narrow_blocks` blocks (reprojection,
  // stretching, pulls: nodes that share a face); a pair of a wider term's nodes outside it
  // (two nodes of a bending ring on opposite sides) is replaced by a bound, see Evaluate.
  BandedProblem(std::vector<Term>& terms, const std::vector<int>& zone, bool narrow)
      : terms_(terms), zone_(zone) {
    index_.assign(zone.empty() ? 0 : *std::max_element(zone.begin(), zone.end()) + 1, -1);
    for (size_t k = 0; k < zone.size(); ++k) index_[zone[k]] = static_cast<int>(k);
    n_ = 3 * static_cast<int>(zone.size());
    band_ = 2;
    for (const Term& t : terms_) {
      if (narrow && t.blocks.size() > kNarrowBlocks) continue;
      int lo = n_, hi = -1;
      for (int b : t.blocks)
        if (Free(b)) {
          lo = std::min(lo, 3 * index_[b]);
          hi = std::max(hi, 3 * index_[b] + 2);
        }
      if (hi >= 0) band_ = std::max(band_, hi - lo);
    }
  }

  // Cost (Ceres' convention: half the sum of the scaled losses), and optionally H and g.
  bool Evaluate(const double* pose, const NodeMatrix& nodes, double* cost, bool linearize) {
    if (linearize) {
      A_.Resize(n_, band_);
      B_.setZero(n_, 6);
      C_.setZero();
      a_.setZero(n_);
      c_.setZero();
    }
    double total = 0;
    std::vector<const double*> params;
    std::vector<std::vector<double>> jac;
    std::vector<double*> jptr;
    std::vector<double> r;
    for (const Term& t : terms_) {
      const int nr = t.cost->num_residuals();
      const auto& sizes = t.cost->parameter_block_sizes();
      params.clear();
      for (int b : t.blocks) params.push_back(b < 0 ? pose : nodes.row(b).data());
      r.assign(nr, 0);
      jac.resize(t.blocks.size());
      jptr.assign(t.blocks.size(), nullptr);
      if (linearize)
        for (size_t k = 0; k < t.blocks.size(); ++k)
          if (t.blocks[k] < 0 || Free(t.blocks[k])) {
            jac[k].resize(nr * sizes[k]);
            jptr[k] = jac[k].data();
          }
      if (!t.cost->Evaluate(params.data(), r.data(), linearize ? jptr.data() : nullptr))
        return false;
      double sq = 0;
      for (double v : r) sq += v * v;
      double rho = sq, w = 1;
      if (t.huber > 0 && sq > t.huber * t.huber) {
        const double n = std::sqrt(sq);
        rho = 2 * t.huber * n - t.huber * t.huber;
        w = t.huber / n;
      }
      total += 0.5 * t.scale * rho;
      if (!linearize) continue;
      const double sw = t.scale * w;
      // The term's Jacobian over its unknown blocks as one dense nr x ncols matrix (pose: its
      // 6 tangent columns), then J^T J and J^T r, scattered block by block.
      int ncols = 0;
      col_.clear();
      for (size_t p = 0; p < t.blocks.size(); ++p) {
        col_.push_back(ncols);
        if (jptr[p]) ncols += t.blocks[p] < 0 ? 6 : 3;
      }
      J_.assign(static_cast<size_t>(nr) * ncols, 0.0);
      for (size_t p = 0; p < t.blocks.size(); ++p) {
        if (!jptr[p]) continue;
        const int cp = t.blocks[p] < 0 ? 6 : 3, sp = sizes[p];
        for (int k = 0; k < nr; ++k)
          for (int i = 0; i < cp; ++i) J_[k * ncols + col_[p] + i] = jac[p][k * sp + i];
      }
      H_.assign(static_cast<size_t>(ncols) * ncols, 0.0);
      g_.assign(ncols, 0.0);
      for (int k = 0; k < nr; ++k) {
        const double* jk = &J_[static_cast<size_t>(k) * ncols];
        const double rk = sw * r[k];
        for (int i = 0; i < ncols; ++i) {
          const double a = sw * jk[i];
          if (a == 0) continue;
          double* hi = &H_[static_cast<size_t>(i) * ncols];
          for (int j = i; j < ncols; ++j) hi[j] += a * jk[j];
          g_[i] += jk[i] * rk;
        }
      }
      auto h = [&](int i, int j) { return i <= j ? H_[i * ncols + j] : H_[j * ncols + i]; };
      for (size_t p = 0; p < t.blocks.size(); ++p) {
        if (!jptr[p]) continue;
        const int bp = t.blocks[p], op = col_[p];
        if (bp < 0) {
          for (int i = 0; i < 6; ++i) c_[i] += g_[op + i];
        } else {
          for (int i = 0; i < 3; ++i) a_[3 * index_[bp] + i] += g_[op + i];
        }
        for (size_t q = p; q < t.blocks.size(); ++q) {
          if (!jptr[q]) continue;
          const int bq = t.blocks[q], oq = col_[q];
          if (bp < 0 && bq < 0) {  // the pose with itself (the only pose block of a term)
            for (int i = 0; i < 6; ++i)
              for (int j = 0; j < 6; ++j) C_(i, j) += h(op + i, oq + j);
          } else if (bp < 0 || bq < 0) {  // pose x node: B(node rows, pose columns)
            const int node = bp < 0 ? bq : bp, on = bp < 0 ? oq : op, opose = bp < 0 ? op : oq;
            const int r0 = 3 * index_[node];
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 6; ++j) B_(r0 + i, j) += h(on + i, opose + j);
          } else if (bp == bq) {  // a node with itself: the lower triangle of its 3 x 3 block
            const int r0 = 3 * index_[bp];
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j <= i; ++j) A_.Lower(r0 + i, r0 + j) += h(op + i, op + j);
          } else {  // two nodes: the block lands once in the lower band
            int r0 = 3 * index_[bp], c0 = 3 * index_[bq], orow = op, ocol = oq;
            if (r0 < c0) {
              std::swap(r0, c0);
              std::swap(orow, ocol);
            }
            if (r0 + 2 - c0 <= band_) {
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) A_.Lower(r0 + i, c0 + j) += h(orow + i, ocol + j);
            } else {
              // Outside the band: J_p^T J_q + J_q^T J_p is bounded by J_p^T J_p + J_q^T J_q
              // (their difference is (J_p - J_q)^T (J_p - J_q) >= 0), so the system stays
              // positive definite and above the true curvature: the step is a safe one and
              // the gradient, hence the minimum, is exact.
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j <= i; ++j) {
                  A_.Lower(r0 + i, r0 + j) += h(orow + i, orow + j);
                  A_.Lower(c0 + i, c0 + j) += h(ocol + i, ocol + j);
                }
            }
          }
        }
      }
    }
    *cost = total;
    return std::isfinite(total);
  }

  SolveResult Solve(const SftOptions& o, double* pose, NodeMatrix* nodes) {
    SolveResult res;
    PoseManifold manifold;
    double cost;
    if (!Evaluate(pose, *nodes, &cost, true)) {
      res.ok = false;
      res.message = "the start point cannot be evaluated (a point behind the camera?)";
      return res;
    }
    res.initial_cost = res.final_cost = cost;
    double lambda = 1e-4;
    for (int it = 0; it < o.iterations_per_round; ++it) {
      bool accepted = false;
      for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
        // The damped system in buffers kept across attempts: a fresh copy of the band per
        // attempt, and another into the solve, cost about a tenth of the time in bench_sft.
        work_ = A_;  // into work_'s storage, allocated once
        Eigen::Matrix<double, 6, 6> C = C_;
        for (int i = 0; i < n_; ++i) work_.Lower(i, i) += lambda * std::max(A_.Lower(i, i), 1e-12);
        for (int i = 0; i < 6; ++i) C(i, i) += lambda * std::max(C_(i, i), 1e-12);
        if (!SolveBandedWithBorderInPlace(&work_, B_, C, -a_, -c_, &dx_, &dy_)) {
          lambda *= 10;
          continue;
        }
        const Eigen::VectorXd& dx = dx_;
        double trial_pose[7];
        manifold.Plus(pose, dy_.data(), trial_pose);
        trial_ = *nodes;
        NodeMatrix& trial = trial_;
        for (size_t k = 0; k < zone_.size(); ++k)
          trial.row(zone_[k]) += dx.segment<3>(3 * k).transpose();
        // The trial is linearised as it is evaluated (kept if accepted, the current system
        // swapped back if not), except after the round's last iteration.
        const bool last = it + 1 == o.iterations_per_round;
        SwapLinearisation();
        double trial_cost;
        if (Evaluate(trial_pose, trial, &trial_cost, !last) && trial_cost < cost) {
          const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
          std::copy(trial_pose, trial_pose + 7, pose);
          *nodes = trial;
          cost = trial_cost;
          lambda = std::max(lambda * 0.3, 1e-10);
          accepted = true;
          ++res.iterations;
          if (decrease < o.function_tolerance) {
            res.final_cost = cost;
            res.message = "converged (relative decrease below the function tolerance)";
            return res;
          }
        } else {
          SwapLinearisation();
          lambda *= 10;
        }
      }
      if (!accepted) {
        res.message = "converged (no step decreases the cost)";
        break;
      }
    }
    res.final_cost = cost;
    if (res.message.empty()) res.message = "maximum iterations reached";
    return res;
  }

 private:
  void SwapLinearisation() {
    std::swap(A_, A_saved_);
    B_.swap(B_saved_);
    std::swap(C_, C_saved_);
    a_.swap(a_saved_);
    std::swap(c_, c_saved_);
  }
  bool Free(int b) const { return b >= 0 && b < static_cast<int>(index_.size()) && index_[b] >= 0; }
  std::vector<Term>& terms_;
  std::vector<int> zone_, index_;
  int n_ = 0, band_ = 0;
  BandMatrix A_;
  Eigen::MatrixXd B_;
  Eigen::Matrix<double, 6, 6> C_;
  Eigen::VectorXd a_;
  Eigen::Matrix<double, 6, 1> c_;
  BandMatrix work_;     // the damped system of an attempt, factorised in place
  Eigen::VectorXd dx_;  // an attempt's step: nodes, pose
  Eigen::Matrix<double, 6, 1> dy_;
  NodeMatrix trial_;    // an attempt's nodes
  BandMatrix A_saved_;  // the other linearisation (SwapLinearisation)
  Eigen::MatrixXd B_saved_;
  Eigen::Matrix<double, 6, 6> C_saved_;
  Eigen::VectorXd a_saved_;
  Eigen::Matrix<double, 6, 1> c_saved_;
  std::vector<int> col_;           // per term: first column of each block in J_
  std::vector<double> J_, H_, g_;  // per term: Jacobian, J^T J (upper), J^T r
};

}  // namespace

SolveResult SolveBanded(std::vector<Term>& terms, const std::vector<int>& zone, bool narrow,
                        const SftOptions& o, double* pose, NodeMatrix* nodes) {
  BandedProblem bp(terms, zone, narrow);
  return bp.Solve(o, pose, nodes);
}

}  // namespace sdslam
