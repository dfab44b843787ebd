#include "slam/deformation/sft_optimizer.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "slam/deformation/energies.h"

namespace sdslam {

bool SftOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (!(reprojection_weight > 0)) return fail("reprojection weight must be > 0");
  if (!(huber_px > 0)) return fail("huber threshold must be > 0");
  if (!(stretch_weight >= 0) || !(bending_weight >= 0) || !(rest_weight >= 0))
    return fail("term weights must be >= 0");
  if ((camera_prior.array() < 0).any()) return fail("camera prior weights must be >= 0");
  if (rings < 0 || rings > 10) return fail("rings out of range 0..10");
  if (outlier_thresholds_px.empty()) return fail("at least one outlier round is needed");
  for (double t : outlier_thresholds_px)
    if (!(t > 0)) return fail("outlier thresholds must be > 0");
  if (iterations_per_round < 1) return fail("iterations per round must be >= 1");
  if (linear_solver != "sparse-cholesky" && linear_solver != "cgnr" && linear_solver != "dense-cholesky")
    return fail("linear solver must be sparse-cholesky, cgnr or dense-cholesky, not '" + linear_solver + "'");
  return true;
}

namespace {

double ReprojectionErrorPx(const Template& t, const EmbeddedPoint& p, const Camera& cam,
                           const Rigid3d& T, const MatrixX3d& X, const Eigen::Vector2d& uv) {
  const Eigen::Vector3d pc = T * PointOnMesh(t.F, X, p);
  if (!(pc.z() > 1e-9)) return std::numeric_limits<double>::infinity();
  return (cam.Project(pc) - uv).norm();
}

}  // namespace

SftSummary OptimizeFrame(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                         const std::vector<SftObservation>& obs, const Camera& camera,
                         const Rigid3d& previous, const SftOptions& o, Rigid3d* cam_from_world,
                         MatrixX3d* X, std::vector<bool>* inlier_out) {
  const auto t0 = std::chrono::steady_clock::now();
  SftSummary s;
  std::string why;
  if (!o.Check(&why)) {
    s.message = why;
    return s;
  }
  s.observations = static_cast<int>(obs.size());
  std::vector<bool> inlier(obs.size(), true);
  for (size_t i = 0; i < obs.size(); ++i)
    if (obs[i].point < 0 || obs[i].point >= static_cast<int>(points.size()) ||
        points[obs[i].point].face < 0)
      inlier[i] = false;

  // Row-major copy of the nodes: Ceres optimises them in place.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> nodes = *X;
  double pose[7];
  PoseToBlock(*cam_from_world, pose);
  const double ell = tmpl.mean_edge;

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

    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    PoseManifold manifold;
    problem.AddParameterBlock(pose, 7, &manifold);
    auto node = [&](int i) { return nodes.row(i).data(); };
    std::set<int> used;
    auto use = [&](int i) {
      if (used.insert(i).second) {
        problem.AddParameterBlock(node(i), 3);
        if (!is_free[i]) problem.SetParameterBlockConstant(node(i));
      }
    };
    // Reprojection, robust.
    for (size_t i = 0; i < obs.size(); ++i) {
      if (!inlier[i]) continue;
      const EmbeddedPoint& p = points[obs[i].point];
      for (int k = 0; k < 3; ++k) use(tmpl.F(p.face, k));
      problem.AddResidualBlock(
          new ReprojectionCost(camera, p.bary, obs[i].uv),
          new ceres::ScaledLoss(new ceres::HuberLoss(o.huber_px), o.reprojection_weight / n_in,
                                ceres::TAKE_OWNERSHIP),
          pose, node(tmpl.F(p.face, 0)), node(tmpl.F(p.face, 1)), node(tmpl.F(p.face, 2)));
    }
    // Stretching: every edge touching a free node.
    std::vector<int> edges;
    for (size_t e = 0; e < tmpl.edges.size(); ++e)
      if (is_free[tmpl.edges[e][0]] || is_free[tmpl.edges[e][1]])
        edges.push_back(static_cast<int>(e));
    if (o.stretch_weight > 0)
      for (int e : edges) {
        const int a = tmpl.edges[e][0], b = tmpl.edges[e][1];
        use(a);
        use(b);
        problem.AddResidualBlock(
            new StretchCost(tmpl.rest_length[e]),
            new ceres::ScaledLoss(nullptr, o.stretch_weight / edges.size(), ceres::TAKE_OWNERSHIP),
            node(a), node(b));
      }
    // Bending: interior nodes whose ring touches a free node.
    if (o.bending_weight > 0 && o.bending != BendingForm::kNone) {
      std::vector<const Template::Ring*> rings;
      for (const auto& r : tmpl.rings) {
        bool touches = is_free[r.node];
        for (int n : r.neighbours) touches = touches || is_free[n];
        if (touches) rings.push_back(&r);
      }
      for (const Template::Ring* r : rings) {
        std::vector<double*> blocks = {node(r->node)};
        use(r->node);
        for (int n : r->neighbours) {
          use(n);
          blocks.push_back(node(n));
        }
        ceres::CostFunction* cost =
            o.bending == BendingForm::kLength
                ? static_cast<ceres::CostFunction*>(new BendingLengthCost(*r, ell))
                : MakeBendingVectorCost(*r, tmpl.V_rest, ell);
        problem.AddResidualBlock(
            cost,
            new ceres::ScaledLoss(nullptr, o.bending_weight / rings.size(), ceres::TAKE_OWNERSHIP),
            blocks);
      }
    }
    // A weak pull of the free nodes toward rest.
    if (o.rest_weight > 0)
      for (int n : zone) {
        use(n);
        problem.AddResidualBlock(
            new RestPullCost(tmpl.V_rest.row(n).transpose(), ell),
            new ceres::ScaledLoss(nullptr, o.rest_weight / zone.size(), ceres::TAKE_OWNERSHIP),
            node(n));
      }
    // The gauge: the free nodes' rigid placement stays near rest.
    if (o.drift_weight > 0 && !zone.empty()) {
      std::vector<Eigen::Vector3d> rest;
      std::vector<double*> blocks;
      for (int n : zone) {
        rest.push_back(tmpl.V_rest.row(n).transpose());
        blocks.push_back(node(n));
      }
      problem.AddResidualBlock(
          new RigidDriftCost(rest, ell),
          new ceres::ScaledLoss(nullptr, o.drift_weight, ceres::TAKE_OWNERSHIP), blocks);
    }
    // Camera motion prior.
    if ((o.camera_prior.array() > 0).any())
      problem.AddResidualBlock(new CameraMotionCost(previous, o.camera_prior.cwiseSqrt()), nullptr,
                               pose);

    ceres::Solver::Options so;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = o.linear_solver == "cgnr"             ? ceres::CGNR
                            : o.linear_solver == "dense-cholesky" ? ceres::DENSE_NORMAL_CHOLESKY
                                                                  : ceres::SPARSE_NORMAL_CHOLESKY;
    // Eigen's simplicial Cholesky: the grid is banded (plus the pose), and CHOLMOD's supernodal
    // BLAS path costs more than it saves at a few hundred unknowns.
    so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    // Eliminate the nodes first and the pose (coupled to all of them) last: no fill-in from it.
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (int i : used)
      if (is_free[i]) ordering->AddElementToGroup(node(i), 0);
    ordering->AddElementToGroup(pose, 1);
    so.linear_solver_ordering = ordering;
    so.max_num_iterations = o.iterations_per_round;
    so.num_threads = o.num_threads;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary cs;
    ceres::Solve(so, &problem, &cs);
    if (round == 0) s.initial_cost = cs.initial_cost;
    s.final_cost = cs.final_cost;
    s.iterations += static_cast<int>(cs.iterations.size()) - 1;
    s.rounds = static_cast<int>(round) + 1;
    s.message = cs.message;
    if (cs.termination_type == ceres::FAILURE || !std::isfinite(cs.final_cost)) {
      s.message = "solver failed: " + cs.message;
      return s;
    }
    // Re-classify every observation with this round's threshold (a point that fits badly
    // because the template is coarse is dropped too: measured on mandala level 4, keeping those
    // makes the pose and shape worse, 7.5 vs 6.3 mm).
    const Rigid3d T = PoseFromBlock(pose);
    const MatrixX3d Xn = nodes;
    for (size_t i = 0; i < obs.size(); ++i) {
      if (obs[i].point < 0 || obs[i].point >= static_cast<int>(points.size()) ||
          points[obs[i].point].face < 0)
        continue;
      inlier[i] = ReprojectionErrorPx(tmpl, points[obs[i].point], camera, T, Xn, obs[i].uv) <=
                  o.outlier_thresholds_px[round];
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

}  // namespace sdslam
