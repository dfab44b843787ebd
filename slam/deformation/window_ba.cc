#include "slam/deformation/window_ba.h"

#include <ceres/ceres.h>

#include <dlfcn.h>

#include <chrono>
#include <cmath>
#include <memory>

#include "core/check.h"
#include "core/status.h"
#include "slam/deformation/energies.h"

namespace sdslam {

namespace {

// CHOLMOD (Debian 12's libcholmod 3, SuiteSparse 5.12) runs the update loop of its supernodal
// factorisation in an OpenMP team of CHOLMOD_OMP_NUM_THREADS = 4 threads, a constant compiled
// into the library, whatever the machine: on the 2-core machine the window's solve takes 1.55x
// the time it takes on one thread (bench_mapping's BM_WindowAdjustment/5, 808 against 526 ms,
// medians of four interleaved runs), the same solution, and in a threaded run those threads take
// the tracking's cores. Nothing else in sdslam uses OpenMP (Ceres is built without it, OpenCV
// with TBB), so OpenMP's parallel regions are made inactive before each solve: max-active-levels
// 0, a team of one. It is set on the calling thread every time, since OpenMP 5 makes it an ICV
// of the thread's data environment, and the window may run on the tracking thread (sequential)
// or on the mapping thread. The runtime is CHOLMOD's own dependency; its entry point is looked
// up once rather than linked, so with a CHOLMOD built without OpenMP there is nothing to find
// and nothing to do.
void KeepOpenMpRegionsSerial() {
  using SetMaxActiveLevels = void (*)(int);
  static const auto set =
      reinterpret_cast<SetMaxActiveLevels>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"));
  if (set) set(0);
}

// Relative stretching of an edge between a keyframe's shape and the rest shape:
// (|Da - Db| - |Ra - Rb|) / d0, d0 the rest length before the adjustment. Blocks Da, Db, Ra, Rb.
struct StretchToRest {
  explicit StretchToRest(double d0) : inv_d0(1 / d0) {}
  template <typename T>
  bool operator()(const T* da, const T* db, const T* ra, const T* rb, T* r) const {
    T d2 = T(0), r2 = T(0);
    for (int k = 0; k < 3; ++k) {
      d2 += (da[k] - db[k]) * (da[k] - db[k]);
      r2 += (ra[k] - rb[k]) * (ra[k] - rb[k]);
    }
    using std::sqrt;
    r[0] = (sqrt(d2) - sqrt(r2)) * inv_d0;
    return true;
  }
  double inv_d0;
};

// A keyframe node's displacement from its rest position, over the mean edge. Blocks D, R.
struct PullToRest {
  explicit PullToRest(double ell) : inv_ell(1 / ell) {}
  template <typename T>
  bool operator()(const T* d, const T* rest, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (d[k] - rest[k]) * inv_ell;
    return true;
  }
  double inv_ell;
};

// The change of a node's Laplacian vector (rest weights) between a keyframe's shape and the
// rest shape, over the mean edge: linear in the positions. Blocks: the keyframe's ring (node,
// neighbours), then the rest shape's.
class LaplacianToRest : public ceres::CostFunction {
 public:
  LaplacianToRest(const Template::Ring& ring, double ell) : w_(ring.weights), inv_ell_(1 / ell) {
    set_num_residuals(3);
    for (size_t b = 0; b < 2 * (w_.size() + 1); ++b) mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* x, double* r, double** jacobians) const override {
    const int n = static_cast<int>(w_.size());
    for (int k = 0; k < 3; ++k) {
      double ld = -x[0][k], lr = -x[n + 1][k];
      for (int j = 0; j < n; ++j) {
        ld += w_[j] * x[1 + j][k];
        lr += w_[j] * x[n + 2 + j][k];
      }
      r[k] = (ld - lr) * inv_ell_;
    }
    if (!jacobians) return true;
    auto diagonal = [&](int block, double value) {
      if (!jacobians[block]) return;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[block]);
      J = Eigen::Matrix3d::Identity() * (value * inv_ell_);
    };
    diagonal(0, -1);
    diagonal(n + 1, 1);
    for (int j = 0; j < n; ++j) {
      diagonal(1 + j, w_[j]);
      diagonal(n + 2 + j, -w_[j]);
    }
    return true;
  }

 private:
  std::vector<double> w_;
  double inv_ell_;
};

// The rest shape's total edge length relative to `total0`, minus one. Blocks: the nodes.
class TotalLengthCost : public ceres::CostFunction {
 public:
  TotalLengthCost(const std::vector<std::array<int, 2>>& edges, int nodes, double total0)
      : edges_(edges), inv_total0_(1 / total0) {
    set_num_residuals(1);
    for (int i = 0; i < nodes; ++i) mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    double total = 0;
    const int n = static_cast<int>(parameter_block_sizes().size());
    if (jacobians)
      for (int i = 0; i < n; ++i)
        if (jacobians[i]) std::fill(jacobians[i], jacobians[i] + 3, 0.0);
    for (const auto& e : edges_) {
      const Eigen::Map<const Eigen::Vector3d> a(x[e[0]]), b(x[e[1]]);
      const Eigen::Vector3d d = a - b;
      const double len = d.norm();
      total += len;
      if (!jacobians || len <= 0) continue;
      const Eigen::Vector3d g = d / len * inv_total0_;
      if (jacobians[e[0]]) Eigen::Map<Eigen::Vector3d>(jacobians[e[0]]) += g;
      if (jacobians[e[1]]) Eigen::Map<Eigen::Vector3d>(jacobians[e[1]]) -= g;
    }
    residuals[0] = total * inv_total0_ - 1;
    return true;
  }

 private:
  std::vector<std::array<int, 2>> edges_;
  double inv_total0_;
};

double ReprojectionRms(const std::vector<WindowBaView>& views, const std::vector<Rigid3d>& poses,
                       const std::vector<MatrixX3d>& nodes, const Template& tmpl,
                       const std::vector<EmbeddedPoint>& points, const std::vector<char>& use,
                       const Camera& camera) {
  double sum = 0;
  int n = 0;
  for (size_t k = 0; k < views.size(); ++k)
    for (size_t i = 0; i < views[k].points.size(); ++i) {
      const int p = views[k].points[i];
      if (!use[p]) continue;
      const Eigen::Vector3d pc = poses[k] * PointOnMesh(tmpl.F, nodes[k], points[p]);
      if (pc.z() <= 0) continue;
      sum += (camera.Project(pc) - views[k].uv[i]).squaredNorm();
      ++n;
    }
  return n > 0 ? std::sqrt(sum / n) : 0;
}

}  // namespace

bool WindowBaOptions::Check(std::string* why) const {
  return CheckOption(keyframes >= 2, "keyframes must be >= 2", why) &&
         CheckOption(min_points >= 3, "min_points must be >= 3", why) &&
         CheckOption(iterations >= 1, "iterations must be >= 1", why) &&
         CheckOption(huber_px > 0, "huber_px must be > 0", why) &&
         CheckOption(reprojection_weight > 0, "reprojection_weight must be > 0", why) &&
         CheckOption(stretch_weight >= 0 && bending_weight >= 0 && rest_weight >= 0 &&
                         rest_prior_weight >= 0,
                     "stretch_weight, bending_weight, rest_weight and rest_prior_weight must be "
                     ">= 0",
                     why) &&
         CheckOption(scale_weight > 0, "scale_weight must be > 0", why) &&
         CheckOption(max_rms_ratio >= 1, "max_rms_ratio must be >= 1", why) &&
         CheckOption(max_rms_px_before > 0, "max_rms_px_before must be > 0", why) &&
         CheckOption(first_keyframes >= 0, "first_keyframes must be >= 0", why);
}

WindowBaResult RefineWindow(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                            const std::vector<WindowBaView>& views, const Camera& camera,
                            const WindowBaOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  WindowBaResult r;
  const int nv = tmpl.num_nodes();
  const int K = static_cast<int>(views.size());
  auto done = [&](std::string message) {
    r.message = std::move(message);
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (K < 2) return done("fewer than 2 keyframes");
  for (const WindowBaView& v : views)
    if (v.nodes.rows() != nv || v.points.size() != v.uv.size())
      return done("a keyframe's nodes or observations do not match the template");
  // The points seen at least twice.
  std::vector<int> seen(points.size(), 0);
  for (const WindowBaView& v : views)
    for (int p : v.points) {
      SDSLAM_CHECK(p >= 0 && p < static_cast<int>(points.size()));
      ++seen[p];
    }
  std::vector<char> use(points.size(), 0);
  for (size_t p = 0; p < points.size(); ++p) {
    use[p] = seen[p] >= 2 && points[p].face >= 0;
    r.points += use[p];
  }
  if (r.points < o.min_points)
    return done("only " + std::to_string(r.points) + " points seen in two keyframes (" +
                std::to_string(o.min_points) + " needed)");

  // The unknowns.
  MatrixX3d rest = tmpl.V_rest;
  std::vector<MatrixX3d> nodes(K);
  std::vector<std::array<double, 7>> pose(K);
  for (int k = 0; k < K; ++k) {
    nodes[k] = views[k].nodes;
    PoseToBlock(views[k].cam_from_world, pose[k].data());
  }
  std::vector<Rigid3d> poses0;
  for (const WindowBaView& v : views) poses0.push_back(v.cam_from_world);
  r.rms_px_before = ReprojectionRms(views, poses0, nodes, tmpl, points, use, camera);
  if (r.rms_px_before > o.max_rms_px_before)
    return done("the observations disagree with the tracked estimate by " +
                std::to_string(r.rms_px_before) + " px RMS (more than " +
                std::to_string(o.max_rms_px_before) + ")");

  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  PoseManifold manifold;
  // Row-major storage so that each node is a contiguous block of 3.
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  Rows R = rest;
  std::vector<Rows> D(K);
  for (int k = 0; k < K; ++k) D[k] = nodes[k];
  auto rn = [&](int i) { return R.row(i).data(); };
  auto dn = [&](int k, int i) { return D[k].row(i).data(); };
  const double ell = tmpl.mean_edge;
  for (int k = 0; k < K; ++k) {
    problem.AddParameterBlock(pose[k].data(), 7, &manifold);
    int n_obs = 0;
    for (int p : views[k].points) n_obs += use[p];
    for (size_t i = 0; i < views[k].points.size(); ++i) {
      const int p = views[k].points[i];
      if (!use[p]) continue;
      const EmbeddedPoint& e = points[p];
      problem.AddResidualBlock(
          new ReprojectionCost(camera, e.bary, views[k].uv[i]),
          new ceres::ScaledLoss(new ceres::HuberLoss(o.huber_px), o.reprojection_weight / n_obs,
                                ceres::TAKE_OWNERSHIP),
          pose[k].data(), dn(k, tmpl.F(e.face, 0)), dn(k, tmpl.F(e.face, 1)),
          dn(k, tmpl.F(e.face, 2)));
      ++r.observations;
    }
    if (o.stretch_weight > 0)
      for (size_t e = 0; e < tmpl.edges.size(); ++e) {
        const int a = tmpl.edges[e][0], b = tmpl.edges[e][1];
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<StretchToRest, 1, 3, 3, 3, 3>(
                new StretchToRest(tmpl.rest_length[e])),
            new ceres::ScaledLoss(nullptr, o.stretch_weight / tmpl.edges.size(),
                                  ceres::TAKE_OWNERSHIP),
            dn(k, a), dn(k, b), rn(a), rn(b));
      }
    if (o.bending_weight > 0)
      for (const Template::Ring& ring : tmpl.rings) {
        std::vector<double*> blocks = {dn(k, ring.node)};
        for (int j : ring.neighbours) blocks.push_back(dn(k, j));
        blocks.push_back(rn(ring.node));
        for (int j : ring.neighbours) blocks.push_back(rn(j));
        problem.AddResidualBlock(
            new LaplacianToRest(ring, ell),
            new ceres::ScaledLoss(nullptr, o.bending_weight / tmpl.rings.size(),
                                  ceres::TAKE_OWNERSHIP),
            blocks);
      }
    if (o.rest_weight > 0)
      for (int i = 0; i < nv; ++i)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<PullToRest, 3, 3, 3>(new PullToRest(ell)),
            new ceres::ScaledLoss(nullptr, o.rest_weight / nv, ceres::TAKE_OWNERSHIP), dn(k, i),
            rn(i));
  }
  if (o.rest_prior_weight > 0)
    for (int i = 0; i < nv; ++i)
      problem.AddResidualBlock(
          new RestPullCost(tmpl.V_rest.row(i).transpose(), ell),
          new ceres::ScaledLoss(nullptr, o.rest_prior_weight / nv, ceres::TAKE_OWNERSHIP), rn(i));
  // Gauge: the oldest pose and the rest shape's total edge length.
  problem.SetParameterBlockConstant(pose[0].data());
  double total0 = 0;
  for (double l : tmpl.rest_length) total0 += l;
  if (total0 <= 0) return done("the template has no edges");
  {
    std::vector<double*> blocks;
    for (int i = 0; i < nv; ++i) blocks.push_back(rn(i));
    problem.AddResidualBlock(new TotalLengthCost(tmpl.edges, nv, total0),
                             new ceres::ScaledLoss(nullptr, o.scale_weight, ceres::TAKE_OWNERSHIP),
                             blocks);
  }
  KeepOpenMpRegionsSerial();
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  // CHOLMOD: the rest shape couples every keyframe's nodes, and its supernodal factorisation
  // is about twice as fast as Eigen's simplicial one here (measured on the 14 x 14 template,
  // 5 keyframes); CGNR was faster per iteration but left the tilt half corrected.
  so.sparse_linear_algebra_library_type =
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ? ceres::SUITE_SPARSE
                                                                            : ceres::EIGEN_SPARSE;
  so.max_num_iterations = o.iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  if (cs.termination_type == ceres::FAILURE || !std::isfinite(cs.final_cost))
    return done("the solve failed: " + cs.message);

  r.rest = R;
  r.nodes.resize(K);
  r.cam_from_world.resize(K);
  for (int k = 0; k < K; ++k) {
    r.nodes[k] = D[k];
    r.cam_from_world[k] = PoseFromBlock(pose[k].data());
  }
  r.rms_px_after = ReprojectionRms(views, r.cam_from_world, r.nodes, tmpl, points, use, camera);
  if (!(r.rms_px_after <= o.max_rms_ratio * r.rms_px_before + 1e-9))
    return done("the reprojection RMS grew from " + std::to_string(r.rms_px_before) + " to " +
                std::to_string(r.rms_px_after) + " px");
  r.ok = true;
  return done("");
}

}  // namespace sdslam
