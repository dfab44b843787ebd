#include "slam/mapping/isometric_refine.h"

#include "core/check.h"

#include "slam/mapping/shape_from_normals.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

namespace sdslam {

bool IsometricRefineOptions::Check(std::string* why) const {
  return CheckOption(neighbours >= 2 && neighbours <= 64, "neighbours must be in 2..64", why) &&
         CheckOption(iterations >= 1, "iterations must be >= 1", why) &&
         CheckOption(huber >= 0, "huber must be >= 0", why) &&
         CheckOption(max_point_rms > 0, "max_point_rms must be > 0", why) &&
         CheckOption(max_points >= 10, "max_points must be >= 10", why) &&
         CheckOption(start_pull >= 0, "start_pull must be >= 0", why);
}

std::vector<std::pair<int, int>> NearestNeighbourEdges(const std::vector<Eigen::Vector2d>& points,
                                                       int k) {
  const int n = static_cast<int>(points.size());
  std::vector<std::pair<int, int>> edges;
  std::vector<std::pair<double, int>> d(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) d[j] = {(points[i] - points[j]).squaredNorm(), j};
    const int m = std::min(k + 1, n);
    std::partial_sort(d.begin(), d.begin() + m, d.end());
    for (int a = 0; a < m; ++a) {
      const int j = d[a].second;
      if (j == i || d[a].first <= 0) continue;
      edges.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

double EdgeLogRatio(const Eigen::Vector3d& yi, const Eigen::Vector3d& yj, const Eigen::Vector3d& ri,
                    const Eigen::Vector3d& rj, const double s[4], double* jacobian) {
  const double di = std::exp(s[0]), dj = std::exp(s[1]), ei = std::exp(s[2]), ej = std::exp(s[3]);
  const Eigen::Vector3d a = di * yi - dj * yj, b = ei * ri - ej * rj;
  const double la2 = std::max(a.squaredNorm(), 1e-300), lb2 = std::max(b.squaredNorm(), 1e-300);
  if (jacobian) {
    jacobian[0] = a.dot(di * yi) / la2;
    jacobian[1] = -a.dot(dj * yj) / la2;
    jacobian[2] = -b.dot(ei * ri) / lb2;
    jacobian[3] = b.dot(ej * rj) / lb2;
  }
  return 0.5 * (std::log(la2) - std::log(lb2));
}

namespace {

// One edge in one view against the same edge in the reference: log(l_v / l_0), scale-free (a
// uniform shrink of every depth changes nothing, so the trivial solution, all depths at 0, is
// not a minimum). Parameters: log-depths of i and j in the view, then in the reference.
class EdgeLengthCost : public ceres::SizedCostFunction<1, 1, 1, 1, 1> {
 public:
  EdgeLengthCost(const Eigen::Vector3d& yi, const Eigen::Vector3d& yj, const Eigen::Vector3d& ri,
                 const Eigen::Vector3d& rj)
      : yi_(yi), yj_(yj), ri_(ri), rj_(rj) {}

  bool Evaluate(double const* const* p, double* residual, double** jac) const override {
    const double s[4] = {p[0][0], p[1][0], p[2][0], p[3][0]};
    double J[4];
    residual[0] = EdgeLogRatio(yi_, yj_, ri_, rj_, s, jac ? J : nullptr);
    if (jac)
      for (int k = 0; k < 4; ++k)
        if (jac[k]) jac[k][0] = J[k];
    return true;
  }

 private:
  Eigen::Vector3d yi_, yj_, ri_, rj_;
};

// w (s - s0): one log-depth against its start.
class StartPullCost : public ceres::SizedCostFunction<1, 1> {
 public:
  StartPullCost(double s0, double w) : s0_(s0), w_(w) {}
  bool Evaluate(double const* const* p, double* residual, double** jac) const override {
    residual[0] = w_ * (p[0][0] - s0_);
    if (jac && jac[0]) jac[0][0] = w_;
    return true;
  }

 private:
  double s0_, w_;
};

Eigen::Vector3d Ray(const Eigen::Vector2d& x) { return Eigen::Vector3d(x.x(), x.y(), 1); }

IsometricRefineSummary RefineAll(const std::vector<std::vector<Eigen::Vector2d>>& x,
                                 const std::vector<std::vector<double>>& initial_depths,
                                 const IsometricRefineOptions& o,
                                 std::vector<std::vector<double>>* depths,
                                 std::vector<bool>* point_ok) {
  const auto t0 = std::chrono::steady_clock::now();
  IsometricRefineSummary s;
  std::string why;
  if (!o.Check(&why)) {
    s.message = why;
    return s;
  }
  const int V = static_cast<int>(x.size());
  const int N = V > 0 ? static_cast<int>(x[0].size()) : 0;
  s.views = V;
  s.points = N;
  if (V < 2) {
    s.message = "isometric refinement needs at least two keyframes";
    return s;
  }
  for (const auto& xv : x)
    if (static_cast<int>(xv.size()) != N) {
      s.message = "isometric refinement: every keyframe must hold the same points";
      return s;
    }
  if (N < o.neighbours + 1 || N < 4) {
    s.message = "isometric refinement: too few points (" + std::to_string(N) + ")";
    return s;
  }
  if (!initial_depths.empty()) {
    bool valid = static_cast<int>(initial_depths.size()) == V || initial_depths.size() == 1;
    for (const auto& dv : initial_depths) {
      valid = valid && static_cast<int>(dv.size()) == N;
      if (!valid) break;
      for (double d : dv) valid = valid && d > 0 && std::isfinite(d);
    }
    if (!valid) {
      s.message =
          "isometric refinement: initial depths must be positive, one per point and keyframe";
      return s;
    }
  }
  const std::vector<std::pair<int, int>> edges = NearestNeighbourEdges(x[0], o.neighbours);
  s.edges = static_cast<int>(edges.size());
  // Log-depths, one block per point and view.
  std::vector<std::vector<double>> logd(V, std::vector<double>(N, 0.0));
  for (size_t v = 0; v < initial_depths.size(); ++v)
    for (int i = 0; i < N; ++i) logd[v][i] = std::log(initial_depths[v][i]);
  if (static_cast<int>(initial_depths.size()) < V) {
    // Fronto-parallel planes for the views not given, at the depth that matches their mean edge
    // length to the reference's.
    double ref = 0;
    for (const auto& [i, j] : edges)
      ref += (std::exp(logd[0][i]) * Ray(x[0][i]) - std::exp(logd[0][j]) * Ray(x[0][j])).norm();
    for (int v = std::max<int>(1, initial_depths.size()); v < V; ++v) {
      double len = 0;
      for (const auto& [i, j] : edges) len += (Ray(x[v][i]) - Ray(x[v][j])).norm();
      const double d = len > 0 ? ref / len : 1.0;
      std::fill(logd[v].begin(), logd[v].end(), std::log(d));
    }
  }
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::HuberLoss loss(o.huber > 0 ? o.huber : 1.0);
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [i, j] = edges[e];
    for (int v = 1; v < V; ++v)
      problem.AddResidualBlock(
          new EdgeLengthCost(Ray(x[v][i]), Ray(x[v][j]), Ray(x[0][i]), Ray(x[0][j])),
          o.huber > 0 ? &loss : nullptr, &logd[v][i], &logd[v][j], &logd[0][i], &logd[0][j]);
  }
  // The scale gauge: the reference point nearest the points' centroid keeps its depth.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : x[0]) centroid += p;
  centroid /= N;
  int anchor = 0;
  for (int i = 1; i < N; ++i)
    if ((x[0][i] - centroid).squaredNorm() < (x[0][anchor] - centroid).squaredNorm()) anchor = i;
  if (problem.HasParameterBlock(&logd[0][anchor]))
    problem.SetParameterBlockConstant(&logd[0][anchor]);
  // A weak pull of every log-depth toward its start (the shift that the held point leaves
  // free is the same for all, so this pull does not fight the scale gauge).
  std::vector<double> start_logd;
  if (o.start_pull > 0) {
    for (int v = 0; v < V; ++v) start_logd.insert(start_logd.end(), logd[v].begin(), logd[v].end());
    for (int v = 0; v < V; ++v)
      for (int i = 0; i < N; ++i) {
        if (v == 0 && i == anchor) continue;
        problem.AddResidualBlock(new StartPullCost(start_logd[v * N + i], o.start_pull), nullptr,
                                 &logd[v][i]);
      }
  }
  // Relative change of each edge per view, for the summary and the per-point gate.
  auto edge_changes = [&](std::vector<double>* point_sse, std::vector<int>* point_n) {
    double sse = 0;
    int n = 0;
    if (point_sse) point_sse->assign(N, 0.0);
    if (point_n) point_n->assign(N, 0);
    for (size_t e = 0; e < edges.size(); ++e) {
      const auto [i, j] = edges[e];
      const double l0 =
          (std::exp(logd[0][i]) * Ray(x[0][i]) - std::exp(logd[0][j]) * Ray(x[0][j])).norm();
      for (int v = 1; v < V; ++v) {
        const double l =
            (std::exp(logd[v][i]) * Ray(x[v][i]) - std::exp(logd[v][j]) * Ray(x[v][j])).norm();
        const double r = l0 > 0 ? (l - l0) / l0 : 0;
        sse += r * r;
        ++n;
        if (point_sse) {
          (*point_sse)[i] += r * r;
          (*point_sse)[j] += r * r;
          ++(*point_n)[i];
          ++(*point_n)[j];
        }
      }
    }
    return n > 0 ? std::sqrt(sse / n) : 0.0;
  };
  s.initial_rms = edge_changes(nullptr, nullptr);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = o.iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.function_tolerance = 1e-6;
  so.parameter_tolerance = 1e-8;
  // Eigen's simplicial Cholesky is 2-3x faster than CHOLMOD at these sizes (500-1500 unknowns).
  so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  s.iterations = static_cast<int>(cs.iterations.size());
  std::vector<double> point_sse;
  std::vector<int> point_n;
  s.final_rms = edge_changes(&point_sse, &point_n);
  // Back to depths, the reference's mean at 1.
  double mean = 0;
  for (int i = 0; i < N; ++i) mean += std::exp(logd[0][i]);
  mean /= N;
  depths->assign(V, std::vector<double>(N));
  for (int v = 0; v < V; ++v)
    for (int i = 0; i < N; ++i) (*depths)[v][i] = std::exp(logd[v][i]) / mean;
  point_ok->assign(N, false);
  for (int i = 0; i < N; ++i) {
    const bool good = point_n[i] > 0 && std::sqrt(point_sse[i] / point_n[i]) <= o.max_point_rms;
    bool finite = true;
    for (int v = 0; v < V; ++v)
      finite = finite && std::isfinite((*depths)[v][i]) && (*depths)[v][i] > 0;
    (*point_ok)[i] = good && finite;
    if ((*point_ok)[i]) ++s.good_points;
  }
  s.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!cs.IsSolutionUsable()) {
    s.message = "isometric refinement: the solver failed (" + cs.message + ")";
    depths->clear();
    point_ok->clear();
    return s;
  }
  if (s.good_points < 4) {
    depths->clear();
    point_ok->clear();
    s.message = "isometric refinement: no consistent isometric shape (" +
                std::to_string(s.good_points) + " points within " +
                std::to_string(o.max_point_rms) + ")";
    return s;
  }
  s.ok = true;
  return s;
}

// A spatially even subset of `points`: farthest-point sampling from the point nearest the
// centroid.
std::vector<int> EvenSubset(const std::vector<Eigen::Vector2d>& points, int m) {
  const int n = static_cast<int>(points.size());
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : points) c += p;
  c /= n;
  int first = 0;
  for (int i = 1; i < n; ++i)
    if ((points[i] - c).squaredNorm() < (points[first] - c).squaredNorm()) first = i;
  std::vector<double> d(n, std::numeric_limits<double>::infinity());
  std::vector<int> subset;
  int next = first;
  while (static_cast<int>(subset.size()) < m) {
    subset.push_back(next);
    int far = -1;
    for (int i = 0; i < n; ++i) {
      d[i] = std::min(d[i], (points[i] - points[next]).squaredNorm());
      if (d[i] > 0 && (far < 0 || d[i] > d[far])) far = i;
    }
    if (far < 0) break;
    next = far;
  }
  std::sort(subset.begin(), subset.end());
  return subset;
}

}  // namespace

IsometricRefineSummary RefineIsometric(const std::vector<std::vector<Eigen::Vector2d>>& x,
                                       const std::vector<std::vector<double>>& initial_depths,
                                       const IsometricRefineOptions& o,
                                       std::vector<std::vector<double>>* depths,
                                       std::vector<bool>* point_ok) {
  depths->clear();
  point_ok->clear();
  const int N = x.empty() ? 0 : static_cast<int>(x[0].size());
  bool same = true;
  for (const auto& xv : x) same = same && static_cast<int>(xv.size()) == N;
  if (!same || N <= o.max_points || x.size() < 2)
    return RefineAll(x, initial_depths, o, depths, point_ok);
  // Solved on an even subset; every view's depths at the other points from a smooth surface
  // through the subset's (over that view's image).
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<int> subset = EvenSubset(x[0], o.max_points);
  std::vector<std::vector<Eigen::Vector2d>> xs(x.size());
  std::vector<std::vector<double>> init(initial_depths.size());
  for (size_t v = 0; v < x.size(); ++v)
    for (int i : subset) xs[v].push_back(x[v][i]);
  for (size_t v = 0; v < initial_depths.size(); ++v)
    for (int i : subset)
      init[v].push_back(initial_depths[v].size() == static_cast<size_t>(N) ? initial_depths[v][i]
                                                                           : 1.0);
  std::vector<std::vector<double>> ds;
  std::vector<bool> ok_s;
  IsometricRefineSummary s = RefineAll(xs, init, o, &ds, &ok_s);
  s.points = N;
  if (!s.ok) return s;
  depths->assign(x.size(), std::vector<double>(N));
  point_ok->assign(N, false);
  ShapeFromNormalsOptions so;
  so.min_points = 4;
  for (size_t v = 0; v < x.size(); ++v) {
    std::vector<Eigen::Vector2d> px;
    std::vector<double> pd;
    for (size_t q = 0; q < subset.size(); ++q)
      if (ok_s[q]) {
        px.push_back(xs[v][q]);
        pd.push_back(ds[v][q]);
      }
    DepthSurface surf;
    const ShapeFromNormalsSummary fs = surf.FitToDepths(px, pd, so);
    if (!fs.ok) {
      s.ok = false;
      s.message = "isometric refinement: interpolating the subset's depths: " + fs.message;
      depths->clear();
      point_ok->clear();
      return s;
    }
    for (int i = 0; i < N; ++i) (*depths)[v][i] = surf.Depth(x[v][i]);
  }
  // The subset keeps its own depths and verdicts; the others are accepted where the subset
  // around them is.
  s.good_points = 0;
  for (size_t q = 0; q < subset.size(); ++q) {
    for (size_t v = 0; v < x.size(); ++v) (*depths)[v][subset[q]] = ds[v][q];
    (*point_ok)[subset[q]] = ok_s[q];
  }
  std::vector<bool> in_subset(N, false);
  for (int i : subset) in_subset[i] = true;
  for (int i = 0; i < N; ++i) {
    if (!in_subset[i]) {
      int nearest = 0;
      for (size_t q = 1; q < subset.size(); ++q)
        if ((x[0][subset[q]] - x[0][i]).squaredNorm() <
            (x[0][subset[nearest]] - x[0][i]).squaredNorm())
          nearest = static_cast<int>(q);
      (*point_ok)[i] = ok_s[nearest];
    }
    if ((*point_ok)[i]) ++s.good_points;
  }
  s.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace sdslam
