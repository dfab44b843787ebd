// Every term's Jacobian against central differences over many random inputs, and the
// invariants: a rigid motion costs no stretching or bending; the Laplacian of a plane is zero.
#include "slam/deformation/energies.h"

#include <gtest/gtest.h>

#include <memory>

#include "core/random.h"

namespace sdslam {
namespace {

// Central differences in each block's tangent space (the pose through PoseManifold::Plus).
void ExpectJacobiansMatch(const ceres::CostFunction& cost, std::vector<std::vector<double>> blocks,
                          const std::vector<bool>& is_pose, double tol, const std::string& what) {
  const int nr = cost.num_residuals();
  const auto& sizes = cost.parameter_block_sizes();
  std::vector<const double*> ptrs;
  for (auto& b : blocks) ptrs.push_back(b.data());
  std::vector<std::vector<double>> jac(blocks.size());
  std::vector<double*> jptr;
  for (size_t b = 0; b < blocks.size(); ++b) {
    jac[b].resize(nr * sizes[b]);
    jptr.push_back(jac[b].data());
  }
  std::vector<double> r0(nr);
  ASSERT_TRUE(cost.Evaluate(ptrs.data(), r0.data(), jptr.data())) << what;
  PoseManifold manifold;
  const double h = 1e-6;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int tangent = is_pose[b] ? 6 : sizes[b];
    for (int k = 0; k < tangent; ++k) {
      std::vector<double> plus = blocks[b], minus = blocks[b];
      if (is_pose[b]) {
        double d[6] = {0, 0, 0, 0, 0, 0};
        d[k] = h;
        manifold.Plus(blocks[b].data(), d, plus.data());
        d[k] = -h;
        manifold.Plus(blocks[b].data(), d, minus.data());
      } else {
        plus[k] += h;
        minus[k] -= h;
      }
      std::vector<const double*> pp = ptrs, pm = ptrs;
      pp[b] = plus.data();
      pm[b] = minus.data();
      std::vector<double> rp(nr), rm(nr);
      ASSERT_TRUE(cost.Evaluate(pp.data(), rp.data(), nullptr));
      ASSERT_TRUE(cost.Evaluate(pm.data(), rm.data(), nullptr));
      for (int i = 0; i < nr; ++i) {
        const double numeric = (rp[i] - rm[i]) / (2 * h);
        const double analytic = jac[b][i * sizes[b] + k];
        EXPECT_NEAR(analytic, numeric, tol * std::max(1.0, std::abs(numeric)))
            << what << ": block " << b << " column " << k << " residual " << i;
      }
    }
  }
}

std::vector<double> V3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
std::vector<double> PoseBlock(const Rigid3d& T) {
  std::vector<double> b(7);
  PoseToBlock(T, b.data());
  return b;
}
Rigid3d RandomPose(Rng* rng, double angle) {
  const Eigen::Vector3d axis =
      Eigen::Vector3d(rng->Gaussian(), rng->Gaussian(), rng->Gaussian()).normalized();
  return Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(rng->Uniform(-angle, angle), axis)),
      Eigen::Vector3d(rng->Uniform(-0.1, 0.1), rng->Uniform(-0.1, 0.1), rng->Uniform(0.5, 0.9)));
}
Eigen::Vector3d RandomPoint(Rng* rng, double s) {
  return {rng->Uniform(-s, s), rng->Uniform(-s, s), rng->Uniform(-s, s)};
}

// A bumpy grid: interior nodes with full rings.
TriangleMesh Bumpy(Rng* rng) {
  TriangleMesh m =
      MakeGridMesh(6, 6, [](double u, double v) { return Eigen::Vector3d(u * 0.3, v * 0.3, 0); });
  for (int i = 0; i < m.num_vertices(); ++i) m.V.row(i) += RandomPoint(rng, 0.01).transpose();
  return m;
}

TEST(Energies, ReprojectionJacobian) {
  Rng rng(1);
  const Camera cam = MakeDefaultCamera(640, 480, 30);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d bary =
        Eigen::Vector3d(rng.Uniform(0.1, 1), rng.Uniform(0.1, 1), rng.Uniform(0.1, 1)).normalized();
    const ReprojectionCost cost(cam, bary / bary.sum(), {rng.Uniform(0, 640), rng.Uniform(0, 480)});
    ExpectJacobiansMatch(cost,
                         {PoseBlock(RandomPose(&rng, 1.0)), V3(RandomPoint(&rng, 0.2)),
                          V3(RandomPoint(&rng, 0.2)), V3(RandomPoint(&rng, 0.2))},
                         {true, false, false, false}, 1e-5, "reprojection");
  }
}

TEST(Energies, StretchRestPullAndCameraPriorJacobians) {
  Rng rng(2);
  for (int i = 0; i < 100; ++i) {
    ExpectJacobiansMatch(StretchCost(rng.Uniform(0.01, 0.1)),
                         {V3(RandomPoint(&rng, 0.1)), V3(RandomPoint(&rng, 0.1))}, {false, false},
                         1e-6, "stretch");
    ExpectJacobiansMatch(RestPullCost(RandomPoint(&rng, 0.1), 0.05), {V3(RandomPoint(&rng, 0.1))},
                         {false}, 1e-6, "rest pull");
    Eigen::Matrix<double, 6, 1> w;
    w << 1, 2, 3, 4, 5, 6;
    ExpectJacobiansMatch(CameraMotionCost(RandomPose(&rng, 2.5), w),
                         {PoseBlock(RandomPose(&rng, 2.5))}, {true}, 1e-5, "camera prior");
  }
}

TEST(Energies, BendingJacobiansBothForms) {
  Rng rng(3);
  for (LaplacianWeights kind :
       {LaplacianWeights::kUniform, LaplacianWeights::kCotangent, LaplacianWeights::kMeanValue}) {
    const TriangleMesh m = Bumpy(&rng);
    const Template t = BuildTemplate(m.V, m.F, kind);
    ASSERT_EQ(t.rings.size(), 16u);  // the 4 x 4 interior nodes of a 6 x 6 grid
    for (const auto& ring : t.rings) {
      // A deformed state: rest plus noise.
      std::vector<std::vector<double>> blocks = {
          V3(Eigen::Vector3d(t.V_rest.row(ring.node)) + RandomPoint(&rng, 0.01))};
      for (int n : ring.neighbours)
        blocks.push_back(V3(Eigen::Vector3d(t.V_rest.row(n)) + RandomPoint(&rng, 0.01)));
      const std::vector<bool> no_pose(blocks.size(), false);
      ExpectJacobiansMatch(BendingLengthCost(ring, t.mean_edge), blocks, no_pose, 1e-5,
                           "bending length");
      std::unique_ptr<ceres::CostFunction> vec(MakeBendingVectorCost(ring, t.V_rest, t.mean_edge));
      ExpectJacobiansMatch(*vec, blocks, no_pose, 1e-5, "bending vector");
    }
  }
}

double Residual(const ceres::CostFunction& c, const std::vector<std::vector<double>>& blocks) {
  std::vector<const double*> p;
  for (const auto& b : blocks) p.push_back(b.data());
  std::vector<double> r(c.num_residuals());
  c.Evaluate(p.data(), r.data(), nullptr);
  double s = 0;
  for (double v : r) s += v * v;
  return std::sqrt(s);
}

TEST(Energies, RigidMotionCostsNoStretchingOrBending) {
  Rng rng(4);
  for (int trial = 0; trial < 10; ++trial) {
    const TriangleMesh m = Bumpy(&rng);
    const Template t = BuildTemplate(m.V, m.F, LaplacianWeights::kMeanValue);
    const Rigid3d T = RandomPose(&rng, 3.0);
    MatrixX3d X(m.V.rows(), 3);
    for (int i = 0; i < m.num_vertices(); ++i)
      X.row(i) = (T * Eigen::Vector3d(m.V.row(i))).transpose();
    for (size_t e = 0; e < t.edges.size(); ++e)
      EXPECT_LT(Residual(StretchCost(t.rest_length[e]),
                         {V3(X.row(t.edges[e][0])), V3(X.row(t.edges[e][1]))}),
                1e-12);
    for (const auto& ring : t.rings) {
      std::vector<std::vector<double>> blocks = {V3(X.row(ring.node))};
      for (int n : ring.neighbours) blocks.push_back(V3(X.row(n)));
      EXPECT_LT(Residual(BendingLengthCost(ring, t.mean_edge), blocks), 1e-9);
      std::unique_ptr<ceres::CostFunction> vec(MakeBendingVectorCost(ring, t.V_rest, t.mean_edge));
      EXPECT_LT(Residual(*vec, blocks), 1e-9);
      // And a real bend does cost something: the node moved 1 cm against its Laplacian
      // (the length form sees only changes along L; the vector form sees any direction).
      const Eigen::Vector3d L = RingLaplacian(ring, X).normalized();
      for (int k = 0; k < 3; ++k) blocks[0][k] -= 0.01 * L[k];
      EXPECT_NEAR(Residual(BendingLengthCost(ring, t.mean_edge), blocks), 0.01 / t.mean_edge, 1e-6);
      EXPECT_GT(Residual(*vec, blocks), 1e-3);
    }
  }
}

TEST(Energies, LaplacianOfAPlaneIsZero) {
  Rng rng(5);
  // A tilted plane with irregular in-plane node positions.
  TriangleMesh m = MakeGridMesh(7, 7, [](double u, double v) { return Eigen::Vector3d(u, v, 0); });
  for (int i = 0; i < m.num_vertices(); ++i) {
    m.V(i, 0) += rng.Uniform(-0.03, 0.03);
    m.V(i, 1) += rng.Uniform(-0.03, 0.03);
  }
  const Rigid3d T = RandomPose(&rng, 1.0);
  for (int i = 0; i < m.num_vertices(); ++i)
    m.V.row(i) = (T * Eigen::Vector3d(m.V.row(i))).transpose();
  for (LaplacianWeights kind : {LaplacianWeights::kCotangent, LaplacianWeights::kMeanValue}) {
    const Template t = BuildTemplate(m.V, m.F, kind);
    for (const auto& ring : t.rings) {
      const Eigen::Vector3d L = RingLaplacian(ring, m.V);
      // Mean-value weights reproduce linear functions: the vector vanishes. Cotangent weights:
      // its component along the normal does (the mean curvature of a plane is zero).
      const Eigen::Vector3d n = T.R() * Eigen::Vector3d::UnitZ();
      if (kind == LaplacianWeights::kMeanValue) {
        EXPECT_LT(L.norm(), 1e-12);
      }
      EXPECT_LT(std::abs(L.dot(n)), 1e-12);
    }
  }
  // On the regular grid, the uniform Laplacian vanishes too.
  const TriangleMesh g = MakeGridMesh(
      5, 5, [](double u, double v) { return Eigen::Vector3d(u, v, 0.3 * u - 0.2 * v); });
  for (const auto& ring : BuildTemplate(g.V, g.F, LaplacianWeights::kUniform).rings)
    EXPECT_LT(RingLaplacian(ring, g.V).norm(), 1e-12);
}

}  // namespace
}  // namespace sdslam
