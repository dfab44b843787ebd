// The banded fast path of the deformable optimisation (sft_problem.h).
#include <algorithm>
#include <cmath>

#include "core/thread_pool.h"
#include "slam/deformation/banded_solver.h"
#include "slam/deformation/energies.h"
#include "slam/deformation/sft_problem.h"

namespace sdslam {

namespace {

// The banded fast path: Levenberg-Marquardt with the Gauss-Newton normal equations (robust
// terms by their first-order weight, as Ceres does without its curvature correction).
class BandedProblem {
  // A term's residuals and parameter pointers while it is evaluated.
  struct Scratch {
    std::vector<double> r;
    std::vector<const double*> params;
  };
  // One Levenberg-Marquardt attempt: the damped system factorised in place, the step (nodes,
  // pose), the trial point and its cost.
  struct Attempt {
    BandMatrix work;
    Eigen::VectorXd dx;
    Eigen::Matrix<double, 6, 1> dy;
    double pose[7];
    NodeMatrix nodes;
    double cost = 0;
    bool solved = false, evaluated = false;
    Scratch scratch;
  };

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
    // Each term's layout: its blocks' columns in its dense Jacobian, their rows in the system,
    // where the cost function writes their Jacobians; the buffers sized for the largest term.
    size_t max_nr = 1, max_blocks = 1, max_cols = 1, max_jac = 1;
    layout_.reserve(terms_.size());
    for (const Term& t : terms_) {
      TermLayout lay;
      lay.nr = t.cost->num_residuals();
      lay.first_block = static_cast<int>(blocks_.size());
      const auto& sizes = t.cost->parameter_block_sizes();
      size_t jac = 0;
      for (size_t p = 0; p < t.blocks.size(); ++p) {
        const int b = t.blocks[p];
        BlockLayout bl;
        bl.sp = sizes[p];
        if (b < 0 || Free(b)) {
          bl.cp = b < 0 ? 6 : 3;
          bl.col = lay.ncols;
          bl.row = b < 0 ? -1 : 3 * index_[b];
          bl.jac_offset = static_cast<int>(jac);
          lay.ncols += bl.cp;
          jac += static_cast<size_t>(lay.nr) * bl.sp;
        }
        blocks_.push_back(bl);
      }
      max_nr = std::max(max_nr, static_cast<size_t>(lay.nr));
      max_blocks = std::max(max_blocks, t.blocks.size());
      max_cols = std::max(max_cols, static_cast<size_t>(lay.ncols));
      max_jac = std::max(max_jac, jac);
      layout_.push_back(lay);
    }
    for (Attempt& at : attempts_) {
      at.scratch.r.resize(max_nr);
      at.scratch.params.resize(max_blocks);
    }
    main_.r.resize(max_nr);
    main_.params.resize(max_blocks);
    jptr_.resize(max_blocks);
    jac_.resize(max_jac);
    J_.resize(max_nr * max_cols);
    H_.resize(max_cols * max_cols);
    g_.resize(max_cols);
  }

  // Cost (Ceres' convention: half the sum of the scaled losses), and optionally H and g.
  // Per term: its Jacobian over its unknown blocks as one dense nr x ncols matrix (pose: its 6
  // tangent columns), then the upper triangle of J^T J and J^T r, scattered block by block.
  // The buffers and each term's layout are set once (the constructor): no allocation, and no
  // zero fill that the first row's products would overwrite. `s`: the residual buffers (an
  // attempt's own when attempts run side by side); a linearisation is the calling thread's.
  bool Evaluate(const double* pose, const NodeMatrix& nodes, double* cost, bool linearize,
                Scratch& s) {
    if (linearize) {
      A_.Resize(n_, band_);
      B_.setZero(n_, 6);
      C_.setZero();
      a_.setZero(n_);
      c_.setZero();
    }
    double total = 0;
    double* const r = s.r.data();
    for (size_t ti = 0; ti < terms_.size(); ++ti) {
      const Term& t = terms_[ti];
      const TermLayout& lay = layout_[ti];
      const int nr = lay.nr, nb = static_cast<int>(t.blocks.size());
      const BlockLayout* blk = &blocks_[lay.first_block];
      for (int p = 0; p < nb; ++p) {
        const int b = t.blocks[p];
        s.params[p] = b < 0 ? pose : nodes.row(b).data();
        if (linearize)  // the Jacobians' buffers are the calling thread's only
          jptr_[p] = blk[p].cp > 0 ? jac_.data() + blk[p].jac_offset : nullptr;
      }
      std::fill_n(r, nr, 0.0);
      if (!t.cost->Evaluate(s.params.data(), r, linearize ? jptr_.data() : nullptr)) return false;
      double sq = 0;
      for (int k = 0; k < nr; ++k) sq += r[k] * r[k];
      double rho = sq, w = 1;
      if (t.huber > 0 && sq > t.huber * t.huber) {
        const double n = std::sqrt(sq);
        rho = 2 * t.huber * n - t.huber * t.huber;
        w = t.huber / n;
      }
      total += 0.5 * t.scale * rho;
      if (!linearize) continue;
      const double sw = t.scale * w;
      const int ncols = lay.ncols;
      double* const J = J_.data();
      for (int p = 0; p < nb; ++p) {
        const BlockLayout& bl = blk[p];
        if (bl.cp == 0) continue;
        const double* jp = jac_.data() + bl.jac_offset;
        for (int k = 0; k < nr; ++k)
          for (int i = 0; i < bl.cp; ++i) J[k * ncols + bl.col + i] = jp[k * bl.sp + i];
      }
      // H = sum over rows of (sw J_k)^T J_k and g = sum of J_k^T (sw r_k), row k by row k; a
      // column whose weighted entry is 0 adds nothing from that row. The first row sets them
      // (0 + its product, as an accumulation from zero gives: -0 becomes +0).
      double* const H = H_.data();
      double* const g = g_.data();
      for (int k = 0; k < nr; ++k) {
        const double* jk = J + static_cast<size_t>(k) * ncols;
        const double rk = sw * r[k];
        for (int i = 0; i < ncols; ++i) {
          const double a = sw * jk[i];
          double* hi = H + static_cast<size_t>(i) * ncols;
          if (k == 0) {
            if (a == 0) {
              std::fill(hi + i, hi + ncols, 0.0);
              g[i] = 0;
              continue;
            }
            for (int j = i; j < ncols; ++j) hi[j] = 0.0 + a * jk[j];
            g[i] = 0.0 + jk[i] * rk;
            continue;
          }
          if (a == 0) continue;
          for (int j = i; j < ncols; ++j) hi[j] += a * jk[j];
          g[i] += jk[i] * rk;
        }
      }
      // Upper triangle only: (i, j) with i <= j.
      auto up = [H, ncols](int i, int j) { return H[i * ncols + j]; };
      for (int p = 0; p < nb; ++p) {
        const BlockLayout& bpl = blk[p];
        if (bpl.cp == 0) continue;
        const int bp = t.blocks[p], op = bpl.col;
        if (bp < 0) {
          for (int i = 0; i < 6; ++i) c_[i] += g[op + i];
        } else {
          for (int i = 0; i < 3; ++i) a_[bpl.row + i] += g[op + i];
        }
        for (int q = p; q < nb; ++q) {
          const BlockLayout& bql = blk[q];
          if (bql.cp == 0) continue;
          const int bq = t.blocks[q], oq = bql.col;
          if (bp < 0 && bq < 0) {  // the pose with itself (the only pose block of a term)
            for (int i = 0; i < 6; ++i)
              for (int j = 0; j < 6; ++j)
                C_(i, j) += i <= j ? up(op + i, oq + j) : up(oq + j, op + i);
          } else if (bp < 0 || bq < 0) {  // pose x node: B(node rows, pose columns)
            // Columns of block p come before those of block q (q > p).
            if (bp < 0) {
              const int r0 = bql.row;
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 6; ++j) B_(r0 + i, j) += up(op + j, oq + i);
            } else {
              const int r0 = bpl.row;
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 6; ++j) B_(r0 + i, j) += up(op + i, oq + j);
            }
          } else if (bp == bq) {  // a node with itself: the lower triangle of its 3 x 3 block
            const int r0 = bpl.row;
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j <= i; ++j) A_.Lower(r0 + i, r0 + j) += up(op + j, op + i);
          } else {  // two nodes: the block lands once in the lower band
            int r0 = bpl.row, c0 = bql.row;
            const bool swapped = r0 < c0;  // then row r0's block is q's
            if (swapped) std::swap(r0, c0);
            const int orow = swapped ? oq : op, ocol = swapped ? op : oq;
            // h(orow + i, ocol + j): the upper entry of the smaller column index, p's.
            auto h = [&](int i, int j) {
              return swapped ? up(ocol + j, orow + i) : up(orow + i, ocol + j);
            };
            if (r0 + 2 - c0 <= band_) {
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) A_.Lower(r0 + i, c0 + j) += h(i, j);
            } else {
              // Outside the band: J_p^T J_p + J_q^T J_q bounds J_p^T J_q + J_q^T J_p (their
              // difference is (J_p - J_q)^T (J_p - J_q) >= 0), so the system stays positive
              // definite and above the true curvature: the step is a safe one and the
              // gradient, hence the minimum, is exact.
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j <= i; ++j) {
                  A_.Lower(r0 + i, r0 + j) += up(orow + j, orow + i);
                  A_.Lower(c0 + i, c0 + j) += up(ocol + j, ocol + i);
                }
            }
          }
        }
      }
    }
    *cost = total;
    return std::isfinite(total);
  }

  // The attempt with damping `lambda` from (pose, nodes) and the current linearisation; reads
  // the problem's state only, so two attempts can run at once.
  void Try(const double* pose, const NodeMatrix& nodes, double lambda, Attempt* at) {
    // The damped system in the attempt's buffers, kept across attempts: a fresh copy of the
    // band per attempt, and another into the solve, cost about a tenth of the time in bench_sft.
    at->work = A_;  // into the attempt's storage, allocated once
    Eigen::Matrix<double, 6, 6> C = C_;
    for (int i = 0; i < n_; ++i) at->work.Lower(i, i) += lambda * std::max(A_.Lower(i, i), 1e-12);
    for (int i = 0; i < 6; ++i) C(i, i) += lambda * std::max(C_(i, i), 1e-12);
    at->evaluated = false;
    at->solved =
        SolveBandedWithBorderInPlace(&at->work, B_, C, -a_, -c_, &at->dx, &at->dy, factorisation_);
    if (!at->solved) return;
    PoseManifold().Plus(pose, at->dy.data(), at->pose);
    at->nodes = nodes;
    for (size_t k = 0; k < zone_.size(); ++k)
      at->nodes.row(zone_[k]) += at->dx.segment<3>(3 * k).transpose();
    at->evaluated = Evaluate(at->pose, at->nodes, &at->cost, false, at->scratch);
  }

  SolveResult Solve(const SftOptions& o, double* pose, NodeMatrix* nodes) {
    SolveResult res;
    double cost;
    if (!Evaluate(pose, *nodes, &cost, true, main_)) {
      res.ok = false;
      res.message = "the start point cannot be evaluated (a point behind the camera?)";
      return res;
    }
    res.initial_cost = res.final_cost = cost;
    factorisation_ = o.banded_factorisation;
    double lambda = o.damping_start;
    constexpr int kMaxAttempts = 8;
    const PairScope helper_polls(o.speculative_attempts);  // while this round runs
    for (int it = 0; it < o.iterations_per_round; ++it) {
      bool accepted = false;
      for (int attempt = 0; attempt < kMaxAttempts && !accepted;) {
        // With `speculative_attempts`, this attempt and the one a rejection would try next
        // (damping_up times the damping, the same linearisation) run side by side; each is
        // computed exactly as alone, and they are taken in order, so the outcome is the same.
        const int run = o.speculative_attempts && attempt + 1 < kMaxAttempts ? 2 : 1;
        const double lambdas[2] = {lambda, lambda * o.damping_up};
        if (run == 2)
          RunPair([&] { Try(pose, *nodes, lambdas[0], &attempts_[0]); },
                  [&] { Try(pose, *nodes, lambdas[1], &attempts_[1]); });
        else
          Try(pose, *nodes, lambda, &attempts_[0]);
        for (int k = 0; k < run && !accepted; ++k, ++attempt) {
          Attempt& at = attempts_[k];
          // A trial is linearised only when accepted and another iteration follows: a
          // rejected one (about half the attempts at level 4) costs a residual pass.
          if (!at.solved || !at.evaluated || !(at.cost < cost)) {
            lambda *= o.damping_up;
            ++res.rejected_attempts;
            continue;
          }
          const double decrease = (cost - at.cost) / std::max(cost, 1e-300);
          std::copy(at.pose, at.pose + 7, pose);
          nodes->swap(at.nodes);  // the next attempt copies the nodes into at.nodes again
          cost = at.cost;
          lambda = std::max(lambda * o.damping_down, 1e-10);
          accepted = true;
          ++res.iterations;
          if (decrease < o.function_tolerance) {
            res.final_cost = cost;
            res.message = "converged (relative decrease below the function tolerance)";
            return res;
          }
          double c;
          if (it + 1 < o.iterations_per_round && !Evaluate(pose, *nodes, &c, true, main_)) {
            res.ok = false;  // the residuals of the pass that accepted it: not expected
            res.message = "an accepted step cannot be linearised";
            return res;
          }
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
  bool Free(int b) const { return b >= 0 && b < static_cast<int>(index_.size()) && index_[b] >= 0; }
  std::vector<Term>& terms_;
  std::vector<int> zone_, index_;
  int n_ = 0, band_ = 0;
  BandedFactorisation factorisation_ = BandedFactorisation::kRightLooking;
  BandMatrix A_;
  Eigen::MatrixXd B_;
  Eigen::Matrix<double, 6, 6> C_;
  Eigen::VectorXd a_;
  Eigen::Matrix<double, 6, 1> c_;
  Scratch main_;  // the calling thread's residual buffers
  Attempt attempts_[2];
  // A term's block: its columns in the term's Jacobian (cp of them from `col`, 0: not an
  // unknown), its rows in the system (3 * its free index; -1: the pose), its parameter size and
  // where its Jacobian (nr x sp, row-major) is written in jac_.
  struct BlockLayout {
    int col = 0, cp = 0, row = -1, sp = 0, jac_offset = 0;
  };
  struct TermLayout {
    int nr = 0, ncols = 0, first_block = 0;
  };
  std::vector<TermLayout> layout_;   // per term
  std::vector<BlockLayout> blocks_;  // every term's blocks, in order
  std::vector<double*> jptr_;
  std::vector<double> jac_;        // a term's Jacobians as the cost function writes them
  std::vector<double> J_, H_, g_;  // a term's Jacobian, J^T J (upper), J^T r
};

}  // namespace

SolveResult SolveBanded(std::vector<Term>& terms, const std::vector<int>& zone, bool narrow,
                        const SftOptions& o, double* pose, NodeMatrix* nodes) {
  BandedProblem bp(terms, zone, narrow);
  return bp.Solve(o, pose, nodes);
}

}  // namespace sdslam
