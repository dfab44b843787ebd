// Every term's Jacobian against central differences over many random inputs, and the
// invariants: a rigid motion costs no stretching or bending; the Laplacian of a plane is zero.
#include "slam/deformation/energies.h"

#include <ceres/manifold_test_utils.h>
#include <gtest/gtest.h>

#include <memory>

#include "core/random.h"
#include "tests/jacobian_check.h"
#include "tests/matchers.h"

namespace sdslam {
namespace {

// Every block's columns against central differences (tests/jacobian_check.h): the blocks
// flattened into one vector, the pose moved through PoseManifold::Plus in its tangent space.
void ExpectJacobiansMatch(const ceres::CostFunction& cost, std::vector<std::vector<double>> blocks,
                          const std::vector<bool>& is_pose, double tol, const std::string& what) {
  const int nr = cost.num_residuals();
  const auto& sizes = cost.parameter_block_sizes();
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int tangent = is_pose[b] ? 6 : sizes[b];
    auto residuals = [&](const std::vector<double>& x, std::vector<double>* r,
                         std::vector<double>* J) {
      std::vector<const double*> ptrs;
      for (size_t c = 0; c < blocks.size(); ++c)
        ptrs.push_back(c == b ? x.data() : blocks[c].data());
      std::vector<std::vector<double>> jac(blocks.size());
      std::vector<double*> jptr(blocks.size(), nullptr);
      if (J) {
        for (size_t c = 0; c < blocks.size(); ++c) {
          jac[c].resize(static_cast<size_t>(nr) * sizes[c]);
          jptr[c] = jac[c].data();
        }
      }
      if (!cost.Evaluate(ptrs.data(), r->data(), J ? jptr.data() : nullptr)) return false;
      if (!J) return true;
      if (is_pose[b]) {  // the ambient 7-column Jacobian times the manifold's PlusJacobian
        PoseManifold manifold;
        double plus_jac[7 * 6];
        manifold.PlusJacobian(x.data(), plus_jac);
        for (int i = 0; i < nr; ++i)
          for (int k = 0; k < 6; ++k) {
            double v = 0;
            for (int a = 0; a < 7; ++a) v += jac[b][i * 7 + a] * plus_jac[a * 6 + k];
            (*J)[i * 6 + k] = v;
          }
      } else {
        *J = jac[b];
      }
      return true;
    };
    auto plus = [&](const std::vector<double>& x, int k, double h, std::vector<double>* out) {
      if (!is_pose[b]) {
        (*out)[k] = x[k] + h;
        return;
      }
      PoseManifold manifold;
      double d[6] = {0, 0, 0, 0, 0, 0};
      d[k] = h;
      manifold.Plus(x.data(), d, out->data());
    };
    testing::ExpectJacobianMatchesCentralDifferences(residuals, blocks[b], nr, tangent, tol,
                                                     what + ", block " + std::to_string(b), plus);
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

TEST(Energies, RigidDriftJacobian) {
  Rng rng(5);
  for (int i = 0; i < 100; ++i) {
    std::vector<Eigen::Vector3d> rest;
    std::vector<std::vector<double>> blocks;
    const int n = 3 + i % 6;
    for (int k = 0; k < n; ++k) {
      rest.push_back(RandomPoint(&rng, 0.2));
      blocks.push_back(V3(rest.back() + RandomPoint(&rng, 0.02)));
    }
    const RigidDriftCost cost(rest, rng.Uniform(0.02, 0.1));
    ExpectJacobiansMatch(cost, blocks, std::vector<bool>(n, false), 1e-6, "rigid drift");
  }
}

// Ceres' own invariants of a manifold (ceres/manifold_test_utils.h) at random poses and steps:
// Plus(x, 0) = x, Minus(x, x) = 0, Minus(Plus(x, d), x) = d, Plus(x, Minus(y, x)) = y,
// MinusJacobian * PlusJacobian = I, and RightMultiplyByPlusJacobian; Plus(x, Minus(y, x)) = y
// as a pose (the quaternion may come back as -q, the same rotation: Ceres' ambient comparison
// would call that a difference). Not HasCorrectPlusJacobian /
// HasCorrectMinusJacobian: by this project's convention (energies.h) the cost functions write
// their tangent Jacobian into the first six ambient columns and PlusJacobian is [I6; 0], not
// the derivative of Plus; ExpectJacobiansMatch above checks the composition that Ceres uses.
TEST(Energies, PoseManifoldInvariants) {
  Rng rng(6);
  PoseManifold manifold;
  for (int i = 0; i < 50; ++i) {
    const std::vector<double> xs = PoseBlock(RandomPose(&rng, 3.0)),
                              ys = PoseBlock(RandomPose(&rng, 3.0));
    const ceres::Vector x = Eigen::Map<const ceres::Vector>(xs.data(), 7);
    const ceres::Vector y = Eigen::Map<const ceres::Vector>(ys.data(), 7);
    ceres::Vector delta(6), zero = ceres::Vector::Zero(6);
    for (int k = 0; k < 6; ++k) delta[k] = rng.Uniform(-0.3, 0.3);
    using namespace ceres;
    EXPECT_THAT(manifold, XPlusZeroIsXAt(x, 1e-12));
    EXPECT_THAT(manifold, XMinusXIsZeroAt(x, 1e-12));
    EXPECT_THAT(manifold, MinusPlusIsIdentityAt(x, delta, 1e-9));
    EXPECT_THAT(manifold, MinusPlusIsIdentityAt(x, zero, 1e-12));
    EXPECT_THAT(manifold, PlusMinusIsIdentityAt(x, x, 1e-12));
    double y_minus_x[6], back[7];
    manifold.Minus(y.data(), x.data(), y_minus_x);
    manifold.Plus(x.data(), y_minus_x, back);
    EXPECT_THAT(PoseFromBlock(back), testing::PoseNear(PoseFromBlock(y.data()), 1e-9, 1e-12));
    EXPECT_THAT(manifold, MinusPlusJacobianIsIdentityAt(x, 1e-12));
    EXPECT_THAT(manifold, HasCorrectRightMultiplyByPlusJacobianAt(x, 1e-12));
  }
  // Plus moves the pose as the header says: R <- Exp(w) R, t <- t + v.
  const Rigid3d T = RandomPose(&rng, 1.0);
  std::vector<double> x = PoseBlock(T), out(7);
  const double d[6] = {0, 0, 0.1, 0.01, 0.02, 0.03};
  manifold.Plus(x.data(), d, out.data());
  const Rigid3d expected(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())) * T.rotation,
      T.translation + Eigen::Vector3d(0.01, 0.02, 0.03));
  EXPECT_THAT(PoseFromBlock(out.data()), testing::PoseNear(expected, 1e-12, 1e-12));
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
