// Time per deformable-tracking optimisation (all its outlier rounds) for 100 / 300 / 1000
// observations on 10x10, 14x14 (the system's) and 20x20 templates, one core, with iterations and
// the final error; and the banded solver's factorisation and bordered solve alone.
//   build/bin/bench_sft --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "core/random.h"
#include "slam/deformation/banded_solver.h"
#include "slam/deformation/sft_optimizer.h"

namespace sdslam {
namespace {

// One tracking step: a 0.6 m sheet bent into a cylinder section (radius 0.5 m, the template at
// rest), seen from 0.7 m; between the previous frame and this one the camera moves 5 mm and
// the sheet stays put. Observations with 0.5 px noise and 5 % gross outliers; the optimiser
// starts from the previous pose and the rest shape. (A single view cannot tell a small
// non-isometric change from a pose change, so the step is kept isometric to be checkable.)
struct Problem {
  Template tmpl;
  std::vector<EmbeddedPoint> points;
  std::vector<SftObservation> obs;
  Camera cam = MakeDefaultCamera(640, 480, 30);
  Rigid3d prev, truth;
  MatrixX3d X_true, X_prev;
  Problem(int grid, int n_obs) {
    const double R = 0.5;
    const TriangleMesh m = MakeGridMesh(grid, grid, [&](double u, double v) {
      const double a = (0.6 * u - 0.3) / R;  // arc length 0.6 m
      return Eigen::Vector3d(R * std::sin(a), 0.6 * v - 0.3, R * (1 - std::cos(a)));
    });
    tmpl = BuildTemplate(m.V, m.F, LaplacianWeights::kMeanValue);
    X_true = X_prev = m.V;
    prev = LookAt({0, 0, -0.7}, {0, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();
    truth = LookAt({0.005, 0, -0.7}, {0.004, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();
    Rng rng(3);
    for (int i = 0; i < n_obs; ++i) {
      EmbeddedPoint p;
      LocateOnGrid(grid, grid, {rng.Uniform(0.02, 0.98), rng.Uniform(0.02, 0.98)}, &p.face,
                   &p.bary);
      points.push_back(p);
      Eigen::Vector2d uv = cam.Project(truth * PointOnMesh(tmpl.F, X_true, p));
      uv += 0.5 * Eigen::Vector2d(rng.Gaussian(), rng.Gaussian());
      if (rng.Uniform() < 0.05) uv += Eigen::Vector2d(30, -25);
      obs.push_back({i, uv});
    }
  }
};

// `final_iterations`: SftOptions::final_round_iterations (the system's default 15 since
// session 38; 0, the optimiser's own default, five a round).
void BM_OptimizeFrame(benchmark::State& state, const char* solver, bool two_starts,
                      int final_iterations = 0) {
  const int grid = static_cast<int>(state.range(0)), n = static_cast<int>(state.range(1));
  const Problem p(grid, n);
  SftOptions o;
  const std::string name = solver;
  if (name == "banded" || name == "banded-serial" || name == "banded-by-rows") {
    o.solver = SftSolver::kBanded;
    o.speculative_attempts = name != "banded-serial";
    if (name == "banded-by-rows") o.banded_factorisation = BandedFactorisation::kByRows;
  } else if (!ParseSftLinearSolver(solver, &o.linear_solver))
    std::abort();  // a benchmark registered with a name the optimiser does not know
  o.num_threads = 1;
  if (two_starts) o.restart_blend = 0.5;  // as `sdslam sft` runs it
  o.final_round_iterations = final_iterations;
  SftSummary s;
  Rigid3d T;
  MatrixX3d X;
  for (auto _ : state) {
    T = p.prev;
    X = p.X_prev;
    s = OptimizeFrame(p.tmpl, p.points, p.obs, p.cam, p.prev, o, &T, &X);
  }
  if (!s.ok) state.SkipWithError(s.message.c_str());
  double err = 0;
  for (int i = 0; i < X.rows(); ++i) err = std::max(err, (X.row(i) - p.X_true.row(i)).norm());
  state.counters["iterations"] = s.iterations;
  state.counters["final_cost"] = s.final_cost;
  state.counters["inliers"] = s.inliers;
  state.counters["rms_px"] = s.rms_reprojection_px;
  state.counters["pose_err_mm"] =
      1000 * (T.Inverse().translation - p.truth.Inverse().translation).norm();
  state.counters["max_node_err_mm"] = 1000 * err;
  state.counters["unknowns"] = 3 * s.free_nodes + 6;
  state.counters["restarted"] = s.restarted;
}
void Sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"grid", "obs"});
  for (int g : {10, 14, 20})
    for (int n : {100, 300, 1000}) b->Args({g, n});
  b->Unit(benchmark::kMillisecond);
}
BENCHMARK_CAPTURE(BM_OptimizeFrame, sparse_cholesky, "sparse-cholesky", false)->Apply(Sizes);
BENCHMARK_CAPTURE(BM_OptimizeFrame, cgnr, "cgnr", false)->Apply(Sizes);
BENCHMARK_CAPTURE(BM_OptimizeFrame, banded, "banded", false)->Apply(Sizes)->UseRealTime();
// The same one attempt at a time (SftOptions::speculative_attempts = false).
BENCHMARK_CAPTURE(BM_OptimizeFrame, banded_serial, "banded-serial", false)->Apply(Sizes);
// The second start toward rest (SftOptions::restart_blend, the `sdslam sft` default).
BENCHMARK_CAPTURE(BM_OptimizeFrame, sparse_cholesky_two_starts, "sparse-cholesky", true)
    ->ArgNames({"grid", "obs"})
    ->Args({10, 300})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeFrame, banded_two_starts, "banded", true)
    ->ArgNames({"grid", "obs"})
    ->Args({10, 300})
    ->Unit(benchmark::kMillisecond);
// The last solve continued to 15 iterations at 1e-8 (the system's default since session 38).
BENCHMARK_CAPTURE(BM_OptimizeFrame, banded_continued, "banded", false, 15)
    ->ArgNames({"grid", "obs"})
    ->Args({14, 300})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// The same with the row-by-row factorisation (the solve until session 38).
BENCHMARK_CAPTURE(BM_OptimizeFrame, banded_continued_by_rows, "banded-by-rows", false, 15)
    ->ArgNames({"grid", "obs"})
    ->Args({14, 300})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_OptimizeFrame, sparse_cholesky_continued, "sparse-cholesky", false, 15)
    ->ArgNames({"grid", "obs"})
    ->Args({14, 300})
    ->Unit(benchmark::kMillisecond);
// The banded factorisation alone, on the band of the system's 14 x 14 template when every node
// is free (588 unknowns, half-width 47: nodes that share a face; 20 x 20: 1200, 65), a random
// SPD matrix: the right-looking form (the default since session 39) and the row-by-row one
// (BandedFactorisation::kByRows, until session 38), each entry a dot product.
BandMatrix RandomBand(int n, int w) {
  BandMatrix A;
  A.Resize(n, w);
  Rng rng(5);
  for (int i = 0; i < n; ++i) {
    for (int j = std::max(0, i - w); j < i; ++j) A.Lower(i, j) = rng.Uniform(-0.1, 0.1);
    A.Lower(i, i) = 2.0 * w;  // diagonally dominant
  }
  return A;
}
void BM_BandedCholesky(benchmark::State& state, bool by_rows) {
  const BandMatrix A0 =
      RandomBand(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  BandMatrix A;
  std::vector<double> inv;
  for (auto _ : state) {
    A = A0;
    const bool ok = BandedCholesky(
        &A, &inv, by_rows ? BandedFactorisation::kByRows : BandedFactorisation::kRightLooking);
    if (!ok) state.SkipWithError("not positive definite");
    benchmark::DoNotOptimize(A.data.data());
  }
}
void BandSizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"n", "band"})->Args({588, 47})->Args({1200, 65})->Unit(benchmark::kMicrosecond);
}
BENCHMARK_CAPTURE(BM_BandedCholesky, banded_cholesky, false)->Apply(BandSizes);
BENCHMARK_CAPTURE(BM_BandedCholesky, banded_cholesky_rows, true)->Apply(BandSizes);
// The whole bordered solve (factorisation, the 6 pose unknowns' Schur complement, the step).
void BM_BandedBorderedSolve(benchmark::State& state, BandedFactorisation f) {
  const int n = static_cast<int>(state.range(0));
  const BandMatrix A0 = RandomBand(n, static_cast<int>(state.range(1)));
  Rng rng(7);
  Eigen::MatrixXd B(n, 6);
  Eigen::VectorXd a(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 6; ++k) B(i, k) = rng.Uniform(-0.3, 0.3);
    a[i] = rng.Uniform(-1, 1);
  }
  const Eigen::Matrix<double, 6, 6> C = 100.0 * n * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::Matrix<double, 6, 1> c = Eigen::Matrix<double, 6, 1>::Ones();
  BandMatrix A;
  Eigen::VectorXd x;
  Eigen::Matrix<double, 6, 1> y;
  for (auto _ : state) {
    A = A0;
    if (!SolveBandedWithBorderInPlace(&A, B, C, a, c, &x, &y, f)) state.SkipWithError("failed");
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK_CAPTURE(BM_BandedBorderedSolve, right_looking, BandedFactorisation::kRightLooking)
    ->Apply(BandSizes);
BENCHMARK_CAPTURE(BM_BandedBorderedSolve, by_rows, BandedFactorisation::kByRows)->Apply(BandSizes);
// Dense normal equations for reference, on the small template only (seconds on the large one).
BENCHMARK_CAPTURE(BM_OptimizeFrame, dense_cholesky, "dense-cholesky", false)
    ->ArgNames({"grid", "obs"})
    ->Args({10, 300})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sdslam

BENCHMARK_MAIN();
