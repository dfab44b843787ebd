#include "slam/deformation/sft_problem.h"

#include <cmath>
#include <memory>
#include <utility>

#include "core/check.h"
#include "slam/deformation/energies.h"

namespace sdslam {

// The terms of eq. 4-5 for the current inliers, with the free nodes.
std::vector<Term> BuildTerms(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                             const std::vector<SftObservation>& obs,
                             const std::vector<bool>& inlier, const std::vector<bool>& is_free,
                             const std::vector<int>& zone, const Camera& camera,
                             const Rigid3d& previous, const SftOptions& o, const MatrixX3d* start) {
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
  // Each free node pulled toward its place in `target`.
  auto pull = [&](const MatrixX3d& target, double weight) {
    for (int n : zone)
      add(new RestPullCost(target.row(n).transpose(), ell), weight / zone.size(), 0, {n});
  };
  if (o.rest_weight > 0) pull(tmpl.V_rest, o.rest_weight);  // a weak pull toward rest
  // The pull toward the nodes the frame started from (SftOptions::start_weight).
  if (o.start_weight > 0 && start != nullptr) pull(*start, o.start_weight);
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

SolveResult SolveWithCeres(std::vector<Term>& terms, const std::vector<bool>& is_free,
                           const SftOptions& o, double* pose, NodeMatrix* nodes) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // The blocks are built here, one per node and the pose, each added once: Ceres' checks for
  // duplicate and aliased blocks have nothing to find.
  po.disable_all_safety_checks = true;
  ceres::Problem problem(po);
  PoseManifold manifold;
  problem.AddParameterBlock(pose, 7, &manifold);
  // Blocks in the order of their first use (the order Ceres' program, and so its fill-reducing
  // ordering's ties, follows).
  std::vector<char> used(nodes->rows(), 0);
  auto block = [&](int b) -> double* {
    if (b < 0) return pose;
    double* p = nodes->row(b).data();
    if (!used[b]) {
      used[b] = 1;
      problem.AddParameterBlock(p, 3);
      if (!is_free[b]) problem.SetParameterBlockConstant(p);
    }
    return p;
  };
  // One loss per kind of term (the terms of a kind share their weight and Huber threshold).
  std::vector<std::unique_ptr<ceres::HuberLoss>> hubers;
  std::vector<std::unique_ptr<ceres::ScaledLoss>> losses;
  std::vector<std::pair<double, double>> loss_keys;  // (scale, huber) of losses[k]
  auto loss_for = [&](double scale, double huber) -> ceres::LossFunction* {
    for (size_t k = 0; k < loss_keys.size(); ++k)
      if (loss_keys[k].first == scale && loss_keys[k].second == huber) return losses[k].get();
    ceres::LossFunction* inner = nullptr;
    if (huber > 0) {
      hubers.push_back(std::make_unique<ceres::HuberLoss>(huber));
      inner = hubers.back().get();
    }
    losses.push_back(
        std::make_unique<ceres::ScaledLoss>(inner, scale, ceres::DO_NOT_TAKE_OWNERSHIP));
    loss_keys.emplace_back(scale, huber);
    return losses.back().get();
  };
  std::vector<double*> blocks;
  for (Term& t : terms) {
    blocks.clear();
    for (int b : t.blocks) blocks.push_back(block(b));
    problem.AddResidualBlock(t.cost.get(), loss_for(t.scale, t.huber), blocks);
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = o.linear_solver == SftLinearSolver::kCgnr ? ceres::CGNR
                          : o.linear_solver == SftLinearSolver::kDenseCholesky
                              ? ceres::DENSE_NORMAL_CHOLESKY
                              : ceres::SPARSE_NORMAL_CHOLESKY;
  // Eigen's simplicial Cholesky: the grid is banded (plus the pose); CHOLMOD's supernodal BLAS
  // path, on one thread, takes the same time at a few hundred unknowns (bench_sft, 14 x 14).
  so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  // Eliminate the nodes first and the pose (coupled to all of them) last: no fill-in from it.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int i = 0; i < static_cast<int>(used.size()); ++i)
    if (used[i] && is_free[i]) ordering->AddElementToGroup(nodes->row(i).data(), 0);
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

}  // namespace sdslam
