#include "slam/deformation/sft_optimizer.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include "core/check.h"
#include "core/enum_names.h"
#include "slam/deformation/banded_solver.h"
#include "slam/deformation/energies.h"

namespace sdslam {

const char* BendingFormName(BendingForm b) {
  return b == BendingForm::kLength ? "length" : b == BendingForm::kVector ? "vector" : "none";
}

bool ParseBendingForm(const std::string& s, BendingForm* b) {
  return ParseByName(s, {BendingForm::kLength, BendingForm::kVector, BendingForm::kNone},
                     BendingFormName, b);
}

const char* SftSolverName(SftSolver s) { return s == SftSolver::kBanded ? "banded" : "ceres"; }

bool ParseSftSolver(const std::string& s, SftSolver* out) {
  return ParseByName(s, {SftSolver::kCeres, SftSolver::kBanded}, SftSolverName, out);
}

const char* SftLinearSolverName(SftLinearSolver s) {
  switch (s) {
    case SftLinearSolver::kCgnr:
      return "cgnr";
    case SftLinearSolver::kDenseCholesky:
      return "dense-cholesky";
    case SftLinearSolver::kSparseCholesky:
      break;
  }
  return "sparse-cholesky";
}

bool ParseSftLinearSolver(const std::string& s, SftLinearSolver* out) {
  return ParseByName(
      s,
      {SftLinearSolver::kSparseCholesky, SftLinearSolver::kCgnr, SftLinearSolver::kDenseCholesky},
      SftLinearSolverName, out);
}

bool SftOptions::Check(std::string* why) const {
  bool thresholds_ok = !outlier_thresholds_px.empty();
  for (double t : outlier_thresholds_px) thresholds_ok = thresholds_ok && t > 0;
  return CheckOption(reprojection_weight > 0, "reprojection_weight must be > 0", why) &&
         CheckOption(huber_px > 0, "huber_px must be > 0", why) &&
         CheckOption(
             stretch_weight >= 0 && bending_weight >= 0 && rest_weight >= 0 && drift_weight >= 0,
             "term weights (stretch, bending, rest, drift) must be >= 0", why) &&
         CheckOption(camera_prior.allFinite() && (camera_prior.array() >= 0).all(),
                     "camera_prior weights must be >= 0", why) &&
         CheckOption(rings >= 0 && rings <= 10, "rings must be in [0, 10]", why) &&
         CheckOption(thresholds_ok, "outlier_thresholds_px needs at least one round, each > 0",
                     why) &&
         CheckOption(iterations_per_round >= 1, "iterations_per_round must be >= 1", why) &&
         CheckOption(restart_blend >= 0 && restart_blend <= 1, "restart_blend must be in [0, 1]",
                     why) &&
         CheckOption(restart_iterations >= 1, "restart_iterations must be >= 1", why) &&
         CheckOption(restart_score_cap_px > 0, "restart_score_cap_px must be > 0", why) &&
         CheckOption(function_tolerance > 0 && function_tolerance < 1,
                     "function_tolerance must be in (0, 1)", why) &&
         CheckOption(num_threads >= 1, "num_threads must be >= 1", why);
}

namespace {

double ReprojectionErrorPx(const Template& t, const EmbeddedPoint& p, const Camera& cam,
                           const Rigid3d& T, const MatrixX3d& X, const Eigen::Vector2d& uv) {
  const Eigen::Vector3d pc = T * PointOnMesh(t.F, X, p);
  if (!(pc.z() > 1e-9)) return std::numeric_limits<double>::infinity();
  return (cam.Project(pc) - uv).norm();
}

}  // namespace

namespace {

// One residual block of the problem, shared by both solvers. Blocks: -1 is the pose, n >= 0 the
// node n.
struct Term {
  std::unique_ptr<ceres::CostFunction> cost;
  double scale = 1;  // the term's weight (ScaledLoss)
  double huber = 0;  // Huber threshold on the residual norm; 0 = squared loss
  std::vector<int> blocks;
};

// The terms of eq. 4-5 for the current inliers, with the free nodes.
std::vector<Term> BuildTerms(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                             const std::vector<SftObservation>& obs,
                             const std::vector<bool>& inlier, const std::vector<bool>& is_free,
                             const std::vector<int>& zone, const Camera& camera,
                             const Rigid3d& previous, const SftOptions& o) {
  std::vector<Term> terms;
  const double ell = tmpl.mean_edge;
  int n_in = 0;
  for (size_t i = 0; i < obs.size(); ++i) n_in += inlier[i];
  auto add = [&](ceres::CostFunction* c, double scale, double huber, std::vector<int> blocks) {
    Term t;
    t.cost.reset(c);
    t.scale = scale;
    t.huber = huber;
    t.blocks = std::move(blocks);
    terms.push_back(std::move(t));
  };
  // Reprojection, robust.
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!inlier[i]) continue;
    const EmbeddedPoint& p = points[obs[i].point];
    add(new ReprojectionCost(camera, p.bary, obs[i].uv), o.reprojection_weight / n_in, o.huber_px,
        {-1, tmpl.F(p.face, 0), tmpl.F(p.face, 1), tmpl.F(p.face, 2)});
  }
  // Stretching: every edge touching a free node.
  std::vector<int> edges;
  for (size_t e = 0; e < tmpl.edges.size(); ++e)
    if (is_free[tmpl.edges[e][0]] || is_free[tmpl.edges[e][1]])
      edges.push_back(static_cast<int>(e));
  if (o.stretch_weight > 0)
    for (int e : edges)
      add(new StretchCost(tmpl.rest_length[e]), o.stretch_weight / edges.size(), 0,
          {tmpl.edges[e][0], tmpl.edges[e][1]});
  // Bending: interior nodes whose ring touches a free node.
  if (o.bending_weight > 0 && o.bending != BendingForm::kNone) {
    std::vector<const Template::Ring*> rings;
    for (const auto& r : tmpl.rings) {
      bool touches = is_free[r.node];
      for (int n : r.neighbours) touches = touches || is_free[n];
      if (touches) rings.push_back(&r);
    }
    for (const Template::Ring* r : rings) {
      std::vector<int> blocks = {r->node};
      blocks.insert(blocks.end(), r->neighbours.begin(), r->neighbours.end());
      ceres::CostFunction* cost =
          o.bending == BendingForm::kLength
              ? static_cast<ceres::CostFunction*>(new BendingLengthCost(*r, ell))
              : MakeBendingVectorCost(*r, tmpl.V_rest, ell);
      add(cost, o.bending_weight / rings.size(), 0, blocks);
    }
  }
  // A weak pull of the free nodes toward rest.
  if (o.rest_weight > 0)
    for (int n : zone)
      add(new RestPullCost(tmpl.V_rest.row(n).transpose(), ell), o.rest_weight / zone.size(), 0,
          {n});
  // The gauge: the free nodes' rigid placement stays near rest.
  if (o.drift_weight > 0 && !zone.empty()) {
    std::vector<Eigen::Vector3d> rest;
    for (int n : zone) rest.push_back(tmpl.V_rest.row(n).transpose());
    add(new RigidDriftCost(rest, ell), o.drift_weight, 0, zone);
  }
  // Camera motion prior.
  if ((o.camera_prior.array() > 0).any())
    add(new CameraMotionCost(previous, o.camera_prior.cwiseSqrt()), 1.0, 0, {-1});
  return terms;
}

using NodeMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct SolveResult {
  bool ok = true;
  std::string message;
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
};

SolveResult SolveWithCeres(std::vector<Term>& terms, const std::vector<bool>& is_free,
                           const SftOptions& o, double* pose, NodeMatrix* nodes) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  PoseManifold manifold;
  problem.AddParameterBlock(pose, 7, &manifold);
  std::set<int> used;
  auto block = [&](int b) -> double* {
    if (b < 0) return pose;
    double* p = nodes->row(b).data();
    if (used.insert(b).second) {
      problem.AddParameterBlock(p, 3);
      if (!is_free[b]) problem.SetParameterBlockConstant(p);
    }
    return p;
  };
  for (Term& t : terms) {
    std::vector<double*> blocks;
    for (int b : t.blocks) blocks.push_back(block(b));
    ceres::LossFunction* loss = new ceres::ScaledLoss(
        t.huber > 0 ? new ceres::HuberLoss(t.huber) : nullptr, t.scale, ceres::TAKE_OWNERSHIP);
    problem.AddResidualBlock(t.cost.get(), loss, blocks);
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = o.linear_solver == SftLinearSolver::kCgnr ? ceres::CGNR
                          : o.linear_solver == SftLinearSolver::kDenseCholesky
                              ? ceres::DENSE_NORMAL_CHOLESKY
                              : ceres::SPARSE_NORMAL_CHOLESKY;
  // Eigen's simplicial Cholesky: the grid is banded (plus the pose), and CHOLMOD's supernodal
  // BLAS path costs more than it saves at a few hundred unknowns.
  so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  // Eliminate the nodes first and the pose (coupled to all of them) last: no fill-in from it.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int i : used)
    if (is_free[i]) ordering->AddElementToGroup(nodes->row(i).data(), 0);
  ordering->AddElementToGroup(pose, 1);
  so.linear_solver_ordering = ordering;
  so.max_num_iterations = o.iterations_per_round;
  so.function_tolerance = o.function_tolerance;
  so.num_threads = o.num_threads;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  SolveResult r;
  r.initial_cost = cs.initial_cost;
  r.final_cost = cs.final_cost;
  r.iterations = static_cast<int>(cs.iterations.size()) - 1;
  r.message = cs.message;
  r.ok = cs.termination_type != ceres::FAILURE && std::isfinite(cs.final_cost);
  return r;
}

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
        BandMatrix A = A_;
        Eigen::Matrix<double, 6, 6> C = C_;
        for (int i = 0; i < n_; ++i) A.Lower(i, i) += lambda * std::max(A_.Lower(i, i), 1e-12);
        for (int i = 0; i < 6; ++i) C(i, i) += lambda * std::max(C_(i, i), 1e-12);
        Eigen::VectorXd dx;
        Eigen::Matrix<double, 6, 1> dy;
        if (!SolveBandedWithBorder(A, B_, C, -a_, -c_, &dx, &dy)) {
          lambda *= 10;
          continue;
        }
        double trial_pose[7];
        manifold.Plus(pose, dy.data(), trial_pose);
        NodeMatrix trial = *nodes;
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
  BandMatrix A_saved_;  // the other linearisation (SwapLinearisation)
  Eigen::MatrixXd B_saved_;
  Eigen::Matrix<double, 6, 6> C_saved_;
  Eigen::VectorXd a_saved_;
  Eigen::Matrix<double, 6, 1> c_saved_;
  std::vector<int> col_;           // per term: first column of each block in J_
  std::vector<double> J_, H_, g_;  // per term: Jacobian, J^T J (upper), J^T r
};

}  // namespace

namespace {

// One solve from the given start: the outlier rounds.
SftSummary SolveFrom(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                     const std::vector<SftObservation>& obs, const Camera& camera,
                     const Rigid3d& previous, const SftOptions& o, Rigid3d* cam_from_world,
                     MatrixX3d* X, std::vector<bool>* inlier_out) {
  const auto t0 = std::chrono::steady_clock::now();
  SftSummary s;
  s.observations = static_cast<int>(obs.size());
  std::vector<bool> inlier(obs.size(), true);
  auto valid = [&](size_t i) {
    return obs[i].point >= 0 && obs[i].point < static_cast<int>(points.size()) &&
           points[obs[i].point].face >= 0;
  };
  for (size_t i = 0; i < obs.size(); ++i) inlier[i] = valid(i);

  // Row-major copy of the nodes: the solvers optimise them in place.
  NodeMatrix nodes = *X;
  double pose[7];
  PoseToBlock(*cam_from_world, pose);

  for (size_t round = 0; round < o.outlier_thresholds_px.size(); ++round) {
    int n_in = 0;
    std::vector<int> faces;
    for (size_t i = 0; i < obs.size(); ++i)
      if (inlier[i]) {
        ++n_in;
        faces.push_back(points[obs[i].point].face);
      }
    if (n_in < 3) {
      s.message =
          "too few observations (" + std::to_string(n_in) + " inliers) to estimate the pose";
      s.inliers = n_in;
      return s;
    }
    const std::vector<int> zone = GrowZone(tmpl, faces, o.rings);
    std::vector<bool> is_free(tmpl.num_nodes(), false);
    for (int n : zone) is_free[n] = true;
    s.free_nodes = static_cast<int>(zone.size());
    std::vector<Term> terms =
        BuildTerms(tmpl, points, obs, inlier, is_free, zone, camera, previous, o);
    SolveResult r;
    if (o.solver == SftSolver::kBanded) {
      BandedProblem bp(terms, zone, o.banded_narrow);
      r = bp.Solve(o, pose, &nodes);
    } else {
      r = SolveWithCeres(terms, is_free, o, pose, &nodes);
    }
    if (round == 0) s.initial_cost = r.initial_cost;
    s.final_cost = r.final_cost;
    s.iterations += r.iterations;
    s.rounds = static_cast<int>(round) + 1;
    s.message = r.message;
    if (!r.ok) {
      s.message = "solver failed: " + r.message;
      return s;
    }
    // Re-classify every observation with this round's threshold (a point that fits badly
    // because the template is coarse is dropped too: measured on mandala level 4, keeping
    // those makes the pose and shape worse, 7.5 vs 6.3 mm).
    const Rigid3d T = PoseFromBlock(pose);
    const MatrixX3d Xn = nodes;
    const std::vector<bool> solved_with = inlier;
    for (size_t i = 0; i < obs.size(); ++i)
      if (valid(i))
        inlier[i] = ReprojectionErrorPx(tmpl, points[obs[i].point], camera, T, Xn, obs[i].uv) <=
                    o.outlier_thresholds_px[round];
    // Nothing changed and the tighter thresholds to come keep the same points: the next round
    // would solve the same problem again.
    if (inlier == solved_with && round + 1 < o.outlier_thresholds_px.size()) {
      bool stable = true;
      for (size_t i = 0; i < obs.size() && stable; ++i)
        if (inlier[i])
          stable = ReprojectionErrorPx(tmpl, points[obs[i].point], camera, T, Xn, obs[i].uv) <=
                   o.outlier_thresholds_px.back();
      if (stable) break;
    }
  }
  *cam_from_world = PoseFromBlock(pose);
  *X = nodes;
  double sse = 0;
  s.inliers = 0;
  for (size_t i = 0; i < obs.size(); ++i)
    if (inlier[i]) {
      ++s.inliers;
      const double e =
          ReprojectionErrorPx(tmpl, points[obs[i].point], camera, *cam_from_world, *X, obs[i].uv);
      sse += e * e;
    }
  s.rms_reprojection_px = s.inliers ? std::sqrt(sse / s.inliers) : 0;
  s.ok = s.inliers >= 3;
  if (!s.ok)
    s.message = "too few inliers after the outlier rounds (" + std::to_string(s.inliers) + ")";
  if (inlier_out) *inlier_out = inlier;
  s.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

// The consensus score of a solution: sum over every observation of min(e^2, cap^2).
double ConsensusScore(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                      const std::vector<SftObservation>& obs, const Camera& camera,
                      const Rigid3d& T, const MatrixX3d& X, double cap_px) {
  double score = 0;
  for (const SftObservation& ob : obs) {
    if (ob.point < 0 || ob.point >= static_cast<int>(points.size()) || points[ob.point].face < 0)
      continue;
    const double e = ReprojectionErrorPx(tmpl, points[ob.point], camera, T, X, ob.uv);
    score += std::isfinite(e) ? std::min(e * e, cap_px * cap_px) : cap_px * cap_px;
  }
  return score;
}

}  // namespace

SftSummary OptimizeFrame(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                         const std::vector<SftObservation>& obs, const Camera& camera,
                         const Rigid3d& previous, const SftOptions& o, Rigid3d* cam_from_world,
                         MatrixX3d* X, std::vector<bool>* inlier_out) {
  std::string why;
  if (!o.Check(&why)) {
    SftSummary s;
    s.message = why;
    return s;
  }
  if (!(o.restart_blend > 0))
    return SolveFrom(tmpl, points, obs, camera, previous, o, cam_from_world, X, inlier_out);
  // The second start, taken before the first solve moves the given one.
  Rigid3d T2 = *cam_from_world;
  MatrixX3d X2 = *X + o.restart_blend * (tmpl.V_rest - *X);
  SftSummary s = SolveFrom(tmpl, points, obs, camera, previous, o, cam_from_world, X, inlier_out);
  SftOptions o2 = o;
  o2.iterations_per_round = o.restart_iterations;
  std::vector<bool> inlier2;
  SftSummary s2 = SolveFrom(tmpl, points, obs, camera, previous, o2, &T2, &X2, &inlier2);
  const double time_ms = s.time_ms + s2.time_ms;
  const int iterations = s.iterations + s2.iterations;
  const double cap = o.restart_score_cap_px;
  if (s2.ok && (!s.ok || ConsensusScore(tmpl, points, obs, camera, T2, X2, cap) <
                             ConsensusScore(tmpl, points, obs, camera, *cam_from_world, *X, cap))) {
    s = s2;
    s.restarted = true;
    *cam_from_world = T2;
    *X = X2;
    if (inlier_out) *inlier_out = inlier2;
  }
  s.time_ms = time_ms;
  s.iterations = iterations;
  return s;
}

}  // namespace sdslam
