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
#include "slam/deformation/energies.h"
#include "slam/deformation/sft_problem.h"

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
         CheckOption(stretch_weight >= 0 && bending_weight >= 0 && rest_weight >= 0 &&
                         drift_weight >= 0 && start_weight >= 0,
                     "term weights (stretch, bending, rest, drift, start) must be >= 0", why) &&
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
         CheckOption(final_round_iterations >= 0, "final_round_iterations must be >= 0", why) &&
         CheckOption(final_round_tolerance > 0 && final_round_tolerance < 1,
                     "final_round_tolerance must be in (0, 1)", why) &&
         CheckOption(num_threads >= 1, "num_threads must be >= 1", why) &&
         CheckOption(damping_start > 0, "damping_start must be > 0", why) &&
         CheckOption(damping_down > 0 && damping_down < 1, "damping_down must be in (0, 1)", why) &&
         CheckOption(damping_up > 1, "damping_up must be > 1", why);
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
  NodeMatrix nodes = *X;  // *X, the start, is written only at the end
  double pose[7];
  PoseToBlock(*cam_from_world, pose);

  int solves = 0;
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
    std::vector<Term> terms = BuildTerms(tmpl, points, obs, inlier, is_free, zone, camera, previous,
                                         o, o.start_weight > 0 ? X : nullptr);
    // One solve of this round's terms from the current pose and nodes.
    auto solve = [&](const SftOptions& so) {
      const SolveResult r = so.solver == SftSolver::kBanded
                                ? SolveBanded(terms, zone, so.banded_narrow, so, pose, &nodes)
                                : SolveWithCeres(terms, is_free, so, pose, &nodes);
      if (solves++ == 0) s.initial_cost = r.initial_cost;
      s.final_cost = r.final_cost;
      s.iterations += r.iterations;
      s.rejected_attempts += r.rejected_attempts;
      s.message = r.ok ? r.message : "solver failed: " + r.message;
      return r;
    };
    // Every observation classified with this round's threshold (a point that fits badly
    // because the template is coarse is dropped too: measured on mandala level 4, keeping
    // those makes the pose and shape worse, 7.5 vs 6.3 mm).
    const std::vector<bool> solved_with = inlier;
    Rigid3d T;
    MatrixX3d Xn;
    auto classify = [&]() {
      T = PoseFromBlock(pose);
      Xn = nodes;
      std::vector<bool> in = solved_with;
      for (size_t i = 0; i < obs.size(); ++i)
        if (valid(i))
          in[i] = ReprojectionErrorPx(tmpl, points[obs[i].point], camera, T, Xn, obs[i].uv) <=
                  o.outlier_thresholds_px[round];
      return in;
    };
    // Nothing changed and the tighter thresholds to come keep the same points: the next round
    // would solve the same problem again.
    auto settled = [&](const std::vector<bool>& in) {  // after classify()
      if (in != solved_with) return false;
      for (size_t i = 0; i < obs.size(); ++i)
        if (in[i] && !(ReprojectionErrorPx(tmpl, points[obs[i].point], camera, T, Xn, obs[i].uv) <=
                       o.outlier_thresholds_px.back()))
          return false;
      return true;
    };
    const SolveResult r = solve(o);
    s.rounds = static_cast<int>(round) + 1;
    if (!r.ok) return s;
    const bool last = round + 1 == o.outlier_thresholds_px.size();
    std::vector<bool> in = classify();
    bool stop = !last && settled(in);
    // The last solve goes on (SftOptions::final_round_iterations).
    if ((last || stop) && o.final_round_iterations > r.iterations) {
      SftOptions more = o;
      more.iterations_per_round = o.final_round_iterations - r.iterations;
      more.function_tolerance = o.final_round_tolerance;
      if (!solve(more).ok) return s;
      in = classify();
      stop = !last && settled(in);
    }
    inlier = std::move(in);
    if (stop) break;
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
  const int rejected = s.rejected_attempts + s2.rejected_attempts;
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
  s.rejected_attempts = rejected;
  return s;
}

}  // namespace sdslam
