#include "slam/deformation/sft_optimizer.h"

#include <gtest/gtest.h>

#include <thread>
#include <tuple>

#include "core/random.h"
#include "slam/deformation/banded_solver.h"

namespace sdslam {
namespace {

// A flat 0.6 m 10x10 template at z = 0 with n points embedded at random (away from the border
// by `margin` of the grid), and their exact observations from a camera pose.
struct FlatSheet {
  Template t;
  Camera cam = MakeDefaultCamera(640, 480, 30);
  std::vector<EmbeddedPoint> pts;
  FlatSheet(int n, double margin, Rng* rng) {
    const TriangleMesh m = MakeGridMesh(10, 10, [](double u, double v) {
      return Eigen::Vector3d(0.6 * u - 0.3, 0.6 * v - 0.3, 0);
    });
    t = BuildTemplate(m.V, m.F, LaplacianWeights::kMeanValue);
    for (int i = 0; i < n; ++i) {
      EmbeddedPoint p;
      LocateOnGrid(10, 10, {rng->Uniform(margin, 1 - margin), rng->Uniform(margin, 1 - margin)},
                   &p.face, &p.bary);
      pts.push_back(p);
    }
  }
  std::vector<SftObservation> Observe(const Rigid3d& cam_from_world) const {
    std::vector<SftObservation> obs;
    for (size_t i = 0; i < pts.size(); ++i)
      obs.push_back(
          {static_cast<int>(i), cam.Project(cam_from_world * PointOnMesh(t.F, t.V_rest, pts[i]))});
    return obs;
  }
};

// A flat 0.6 m template at z = 0, seen from z = -0.7 by a camera that moves; exact observations
// of 150 embedded points: the pose comes back exactly and the surface stays flat.
TEST(SftOptimizer, RecoversAMovedCameraOnARigidTemplate) {
  Rng rng(7);
  const FlatSheet sheet(150, 0.05, &rng);
  const Template& t = sheet.t;
  const Camera& cam = sheet.cam;
  const auto& pts = sheet.pts;
  const Rigid3d prev = LookAt({0, 0, -0.7}, {0, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();
  const Rigid3d truth =
      LookAt({0.03, -0.02, -0.68}, {0.01, 0, 0}, Eigen::Vector3d(0.05, 1, 0)).Inverse();
  std::vector<SftObservation> obs = sheet.Observe(truth);
  // 10 gross outliers.
  for (int i = 0; i < 10; ++i)
    obs[i * 7].uv += Eigen::Vector2d(rng.Uniform(20, 40), rng.Uniform(-40, -20));
  Rigid3d T = prev;
  MatrixX3d X = t.V_rest;
  SftOptions o;
  o.camera_prior.setConstant(1e-6);  // the camera really moved: almost no prior
  std::vector<bool> inlier;
  const SftSummary s = OptimizeFrame(t, pts, obs, cam, prev, o, &T, &X, &inlier);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_LT((T.translation - truth.translation).norm(), 1e-4);
  EXPECT_LT(T.rotation.angularDistance(truth.rotation), 1e-4);
  EXPECT_LT((X - t.V_rest).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(s.inliers, 140);
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(inlier[i * 7]);
  EXPECT_LT(s.rms_reprojection_px, 0.05);
  EXPECT_GT(s.iterations, 0);
}

// A previous estimate far off: the flat template's nodes start on an egg-crate of +-15 cm. One
// start ends 8 mm off within its iterations; the second start, halfway to rest, reaches the
// truth, and the consensus score keeps it.
TEST(SftOptimizer, ASecondStartTowardRestRecoversAFarStart) {
  Rng rng(11);
  const FlatSheet sheet(200, 0.02, &rng);
  const Template& t = sheet.t;
  const Camera& cam = sheet.cam;
  const auto& pts = sheet.pts;
  const Rigid3d truth = LookAt({0.02, 0.01, -0.7}, {0, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();
  const std::vector<SftObservation> obs = sheet.Observe(truth);
  MatrixX3d far = t.V_rest;
  for (int i = 0; i < far.rows(); ++i)
    far(i, 2) = -0.15 * std::sin(far(i, 0) / 0.3 * 5) * std::sin(far(i, 1) / 0.3 * 3);
  SftOptions one;
  SftOptions two = one;
  two.restart_blend = 0.5;
  Rigid3d T1 = truth, T2 = truth;
  MatrixX3d X1 = far, X2 = far;
  const SftSummary s1 = OptimizeFrame(t, pts, obs, cam, truth, one, &T1, &X1);
  const SftSummary s2 = OptimizeFrame(t, pts, obs, cam, truth, two, &T2, &X2);
  ASSERT_TRUE(s2.ok) << s2.message;
  EXPECT_TRUE(s2.restarted);
  EXPECT_FALSE(s1.restarted);
  const double err1 = (X1 - t.V_rest).rowwise().norm().maxCoeff();
  const double err2 = (X2 - t.V_rest).rowwise().norm().maxCoeff();
  EXPECT_GT(err1, 0.004) << "one start already converged: the test shows nothing";
  EXPECT_LT(err2, 0.001);
  EXPECT_LT((T2.Inverse().translation - truth.Inverse().translation).norm(), 1e-4);
  EXPECT_GT(s2.iterations, s1.iterations);
  // Off by default, and the bad blend is refused.
  EXPECT_EQ(SftOptions().restart_blend, 0.0);
  SftOptions bad;
  bad.restart_blend = 1.5;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("restart_blend must be in [0, 1]"), std::string::npos) << why;
}

// The pull toward the start (SftOptions::start_weight): the sheet is bent into a bump (3 cm)
// and seen exactly from a moved camera, the frame starts from the bent shape and the last
// pose. Without the pull, the rest pull and the bending term draw the nodes toward the flat
// rest shape; with it they stay on the start, which is the answer, and the pose moves freely to
// the truth. Both solvers.
TEST(SftOptimizer, ThePullTowardTheStartHoldsTheShapeAndLeavesThePoseFree) {
  Rng rng(5);
  FlatSheet sheet(60, 0.05, &rng);
  const Template& t = sheet.t;
  MatrixX3d bent = t.V_rest;
  for (int i = 0; i < bent.rows(); ++i)
    bent(i, 2) = -0.03 * std::exp(-(bent(i, 0) * bent(i, 0) + bent(i, 1) * bent(i, 1)) / 0.02);
  const Rigid3d prev = LookAt({0, 0, -0.7}, {0, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();
  const Rigid3d truth =
      LookAt({0.02, -0.01, -0.69}, {0.005, 0, 0}, Eigen::Vector3d(0.03, 1, 0)).Inverse();
  std::vector<SftObservation> obs;
  for (size_t i = 0; i < sheet.pts.size(); ++i)
    obs.push_back(
        {static_cast<int>(i), sheet.cam.Project(truth * PointOnMesh(t.F, bent, sheet.pts[i]))});
  for (SftSolver solver : {SftSolver::kCeres, SftSolver::kBanded}) {
    SCOPED_TRACE(SftSolverName(solver));
    SftOptions free_shape;
    free_shape.solver = solver;
    free_shape.camera_prior.setConstant(1e-6);
    free_shape.rest_weight = 30;  // a strong pull to rest, which the start's pull must overcome
    SftOptions held = free_shape;
    held.start_weight = 1e4;
    Rigid3d T1 = prev, T2 = prev;
    MatrixX3d X1 = bent, X2 = bent;
    const SftSummary s1 = OptimizeFrame(t, sheet.pts, obs, sheet.cam, prev, free_shape, &T1, &X1);
    const SftSummary s2 = OptimizeFrame(t, sheet.pts, obs, sheet.cam, prev, held, &T2, &X2);
    ASSERT_TRUE(s1.ok && s2.ok) << s1.message << " / " << s2.message;
    const double moved1 = (X1 - bent).rowwise().norm().maxCoeff();
    const double moved2 = (X2 - bent).rowwise().norm().maxCoeff();
    EXPECT_GT(moved1, 0.01) << "the shape stays without the pull: the test shows nothing";
    EXPECT_LT(moved2, 0.1 * moved1) << moved1;
    EXPECT_LT(moved2, 1e-3);
    EXPECT_LT((T2.Inverse().translation - truth.Inverse().translation).norm(), 5e-4);
    EXPECT_LT(T2.rotation.angularDistance(truth.rotation), 1e-3);
  }
  SftOptions bad;
  bad.start_weight = -1;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("start"), std::string::npos) << why;
}

TEST(SftOptimizer, TooFewObservationsIsAnExpectedFailure) {
  const TriangleMesh m =
      MakeGridMesh(4, 4, [](double u, double v) { return Eigen::Vector3d(u, v, 0); });
  const Template t = BuildTemplate(m.V, m.F, LaplacianWeights::kMeanValue);
  Rigid3d T = LookAt({0.5, 0.5, -1}, {0.5, 0.5, 0}, Eigen::Vector3d::UnitY()).Inverse();
  MatrixX3d X = t.V_rest;
  const SftSummary s =
      OptimizeFrame(t, {}, {}, MakeDefaultCamera(640, 480, 30), T, SftOptions(), &T, &X);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("too few observations"), std::string::npos);
}

}  // namespace
}  // namespace sdslam

namespace sdslam {
namespace {

TEST(BandedSolver, MatchesADenseSolve) {
  Rng rng(11);
  const int n = 40, band = 7;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - band); j <= i; ++j) A(i, j) = A(j, i) = rng.Uniform(-1, 1);
  A += 2.0 * band * Eigen::MatrixXd::Identity(n, n);  // diagonally dominant: SPD
  Eigen::MatrixXd B(n, 6);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 6; ++k) B(i, k) = rng.Uniform(-0.5, 0.5);
  Eigen::Matrix<double, 6, 6> C = 30 * Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::VectorXd a(n);
  for (int i = 0; i < n; ++i) a[i] = rng.Gaussian();
  Eigen::Matrix<double, 6, 1> c;
  for (int k = 0; k < 6; ++k) c[k] = rng.Gaussian();
  BandMatrix Ab;
  Ab.Resize(n, band);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - band); j <= i; ++j) Ab.Lower(i, j) = A(i, j);
  Eigen::VectorXd x;
  Eigen::Matrix<double, 6, 1> y;
  ASSERT_TRUE(SolveBandedWithBorder(Ab, B, C, a, c, &x, &y));
  Eigen::MatrixXd M(n + 6, n + 6);
  M << A, B, B.transpose(), C;
  Eigen::VectorXd rhs(n + 6);
  rhs << a, c;
  const Eigen::VectorXd ref = M.ldlt().solve(rhs);
  EXPECT_LT((x - ref.head(n)).norm(), 1e-10);
  EXPECT_LT((y - ref.tail(6)).norm(), 1e-10);
}

// A 0.5 m wavy sheet, grid x grid, z = amp sin(fu u + fv v), seen from 0.6 m in front.
Template WavySheet(int grid, double amp, double fu, double fv) {
  const TriangleMesh m = MakeGridMesh(grid, grid, [&](double u, double v) {
    return Eigen::Vector3d(0.5 * u - 0.25, 0.5 * v - 0.25, amp * std::sin(fu * u + fv * v));
  });
  return BuildTemplate(m.V, m.F, LaplacianWeights::kMeanValue);
}
const Rigid3d kFront = LookAt({0, 0, -0.6}, {0, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();

// The banded fast path minimises the same cost as Ceres: same final cost on the same problem.
TEST(SftOptimizer, BandedFastPathReachesTheCeresCost) {
  const Template t = WavySheet(8, 0.03, 6, 0);
  const Camera cam = MakeDefaultCamera(640, 480, 30);
  Rng rng(8);
  std::vector<EmbeddedPoint> pts;
  std::vector<SftObservation> obs;
  const Rigid3d prev = kFront;
  const Rigid3d truth =
      LookAt({0.01, 0.004, -0.61}, {0.005, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();
  for (int i = 0; i < 200; ++i) {
    EmbeddedPoint p;
    LocateOnGrid(8, 8, {rng.Uniform(0.05, 0.95), rng.Uniform(0.05, 0.95)}, &p.face, &p.bary);
    pts.push_back(p);
    obs.push_back({i, cam.Project(truth * PointOnMesh(t.F, t.V_rest, p)) +
                          0.5 * Eigen::Vector2d(rng.Gaussian(), rng.Gaussian())});
  }
  SftOptions o;
  o.iterations_per_round = 30;
  Rigid3d T1 = prev, T2 = prev;
  MatrixX3d X1 = t.V_rest, X2 = t.V_rest;
  const SftSummary ceres = OptimizeFrame(t, pts, obs, cam, prev, o, &T1, &X1);
  o.solver = SftSolver::kBanded;
  const SftSummary banded = OptimizeFrame(t, pts, obs, cam, prev, o, &T2, &X2);
  ASSERT_TRUE(ceres.ok && banded.ok) << ceres.message << " / " << banded.message;
  EXPECT_NEAR(banded.final_cost, ceres.final_cost, 1e-3 * ceres.final_cost);
  EXPECT_LT((T1.translation - T2.translation).norm(), 1e-4);
  EXPECT_LT((X1 - X2).cwiseAbs().maxCoeff(), 1e-4);
  // The exact Gauss-Newton matrix in the double band reaches the same minimum as the narrow
  // band with bending's wide couplings bounded on the diagonal (the default).
  o.banded_narrow = false;
  Rigid3d T3 = prev;
  MatrixX3d X3 = t.V_rest;
  const SftSummary wide = OptimizeFrame(t, pts, obs, cam, prev, o, &T3, &X3);
  ASSERT_TRUE(wide.ok) << wide.message;
  EXPECT_NEAR(wide.final_cost, ceres.final_cost, 1e-3 * ceres.final_cost);
  EXPECT_LT((X3 - X2).cwiseAbs().maxCoeff(), 1e-4);
}

// A bent 12 x 12 sheet seen from a far start (the rest shape, kFront), 300 points with 0.7 px
// noise and 10 % of them 15 px outliers: rounds that reject damped steps.
struct FarBentSheet {
  Template t = WavySheet(12, 0.02, 5, 2);
  Camera cam = MakeDefaultCamera(640, 480, 30);
  std::vector<EmbeddedPoint> pts;
  std::vector<SftObservation> obs;
  Rigid3d prev = kFront;
  Rigid3d truth = LookAt({0.03, 0.01, -0.58}, {0.01, 0, 0}, Eigen::Vector3d::UnitY()).Inverse();
  MatrixX3d bent = t.V_rest;
  FarBentSheet() {
    Rng rng(21);
    for (int i = 0; i < bent.rows(); ++i) bent(i, 2) += 0.04 * bent(i, 0) * bent(i, 0) / 0.0625;
    for (int i = 0; i < 300; ++i) {
      EmbeddedPoint p;
      LocateOnGrid(12, 12, {rng.Uniform(0.05, 0.95), rng.Uniform(0.05, 0.95)}, &p.face, &p.bary);
      pts.push_back(p);
      Eigen::Vector2d uv = cam.Project(truth * PointOnMesh(t.F, bent, p)) +
                           0.7 * Eigen::Vector2d(rng.Gaussian(), rng.Gaussian());
      if (i % 10 == 0) uv += Eigen::Vector2d(rng.Uniform(-15, 15), rng.Uniform(-15, 15));
      obs.push_back({i, uv});
    }
  }
};

// Attempts side by side (SftOptions::speculative_attempts, the default) give the result of
// one at a time to the bit: a bent sheet from a far start with noise and outliers, so that
// rounds reject damped steps (the speculative attempt is the one taken then) and end with
// no step that lowers the cost. Called repeatedly, from two threads at once too.
TEST(SftOptimizer, AttemptsSideBySideGiveTheSerialResultToTheBit) {
  const FarBentSheet sheet;
  const auto& [t, cam, pts, obs, prev, truth, bent] = sheet;
  SftOptions o;
  o.solver = SftSolver::kBanded;
  o.iterations_per_round = 12;
  auto solve = [&](bool speculative, Rigid3d* T, MatrixX3d* X) {
    SftOptions oo = o;
    oo.speculative_attempts = speculative;
    *T = prev;
    *X = t.V_rest;
    return OptimizeFrame(t, pts, obs, cam, prev, oo, T, X);
  };
  Rigid3d T0;
  MatrixX3d X0;
  const SftSummary serial = solve(false, &T0, &X0);
  ASSERT_TRUE(serial.ok) << serial.message;
  ASSERT_GT(serial.rejected_attempts, 3) << "the case must reject steps to test anything";
  auto same = [&](const SftSummary& s, const Rigid3d& T, const MatrixX3d& X) {
    EXPECT_EQ(s.iterations, serial.iterations);
    EXPECT_EQ(s.rejected_attempts, serial.rejected_attempts);
    EXPECT_EQ(s.inliers, serial.inliers);
    EXPECT_EQ(s.final_cost, serial.final_cost);  // exactly: the same arithmetic
    EXPECT_EQ(T.translation, T0.translation);
    EXPECT_EQ(T.rotation.coeffs(), T0.rotation.coeffs());
    EXPECT_EQ(X, X0);
  };
  for (int call = 0; call < 5; ++call) {
    Rigid3d T;
    MatrixX3d X;
    same(solve(true, &T, &X), T, X);
  }
  std::vector<std::thread> callers;
  std::vector<Rigid3d> Ts(2);
  std::vector<MatrixX3d> Xs(2);
  std::vector<SftSummary> ss(2);
  for (int c = 0; c < 2; ++c) callers.emplace_back([&, c] { ss[c] = solve(true, &Ts[c], &Xs[c]); });
  for (std::thread& th : callers) th.join();
  for (int c = 0; c < 2; ++c) same(ss[c], Ts[c], Xs[c]);
}

// The last solve continued (SftOptions::final_round_iterations): on a bent sheet from a far
// start with noise and outliers, five iterations a round leave Ceres and the banded solver at
// different points (their paths differ); continued to the final tolerance, both reach the
// same minimum, and the rounds' inliers are the same.
TEST(SftOptimizer, TheContinuedLastSolveIsTheSameForBothSolvers) {
  const FarBentSheet sheet;
  const auto& [t, cam, pts, obs, prev, truth, bent] = sheet;
  struct Out {
    SftSummary s;
    Rigid3d T;
    MatrixX3d X;
    std::vector<bool> inlier;
  };
  auto solve = [&](SftSolver solver, int final_iterations, double tol = 1e-8) {
    SftOptions o;
    o.solver = solver;
    o.final_round_iterations = final_iterations;
    o.final_round_tolerance = tol;
    Out out{{}, prev, t.V_rest, {}};
    out.s = OptimizeFrame(t, pts, obs, cam, prev, o, &out.T, &out.X, &out.inlier);
    return out;
  };
  auto apart_mm = [](const Out& a, const Out& b) {
    return 1000 * (a.X - b.X).rowwise().norm().maxCoeff();
  };
  const Out ceres5 = solve(SftSolver::kCeres, 0), banded5 = solve(SftSolver::kBanded, 0);
  ASSERT_TRUE(ceres5.s.ok && banded5.s.ok) << ceres5.s.message << " / " << banded5.s.message;
  // The case must leave the five-iteration solves apart to test anything.
  ASSERT_GT(apart_mm(ceres5, banded5), 0.5);
  // Continued to a tight tolerance, both reach the same minimum (0.001 mm apart measured).
  const Out ceres = solve(SftSolver::kCeres, 600, 1e-14),
            banded = solve(SftSolver::kBanded, 600, 1e-14);
  ASSERT_TRUE(ceres.s.ok && banded.s.ok) << ceres.s.message << " / " << banded.s.message;
  EXPECT_LT(apart_mm(ceres, banded), 0.01) << "five iterations: " << apart_mm(ceres5, banded5);
  EXPECT_NEAR(banded.s.final_cost, ceres.s.final_cost, 1e-8 * ceres.s.final_cost);
  EXPECT_LT(1000 * (ceres.T.translation - banded.T.translation).norm(), 0.01);
  EXPECT_EQ(ceres.inlier, banded.inlier);
  // The default final tolerance (1e-8) takes the banded solver most of the way (0.04 mm
  // measured; 32 iterations against five rounds' 5 each).
  const Out banded8 = solve(SftSolver::kBanded, 60);
  EXPECT_GT(banded8.s.iterations, banded5.s.iterations);
  EXPECT_LT(apart_mm(banded8, banded), 0.1);
  EXPECT_GT(apart_mm(banded5, banded), 0.3);  // 0.67 measured (Ceres at five: 7.1 mm)
  SftOptions bad;
  bad.final_round_iterations = -1;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("final_round_iterations must be >= 0"), std::string::npos) << why;
}

// The damping schedule's options (SftOptions::damping_*) are checked: a start that is not
// positive, a fall that does not fall and a rise that does not rise are refused.
TEST(SftOptimizer, TheDampingScheduleIsChecked) {
  for (auto [start, down, up, msg] : {std::tuple{0.0, 0.3, 10.0, "damping_start must be > 0"},
                                      std::tuple{1e-4, 1.0, 10.0, "damping_down must be in (0, 1)"},
                                      std::tuple{1e-4, 0.3, 1.0, "damping_up must be > 1"}}) {
    SftOptions bad;
    bad.damping_start = start;
    bad.damping_down = down;
    bad.damping_up = up;
    std::string why;
    EXPECT_FALSE(bad.Check(&why)) << msg;
    EXPECT_NE(why.find(msg), std::string::npos) << why;
  }
  std::string why;
  EXPECT_TRUE(SftOptions().Check(&why)) << why;
}

}  // namespace
}  // namespace sdslam
