#include "core/metrics/scale_fit.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/metrics/sim3.h"
#include "core/random.h"

namespace sdslam {
namespace {

PointList RandomCloud(Rng* rng, int n) {
  PointList Q;
  for (int i = 0; i < n; ++i)
    Q.push_back({rng->Uniform(-0.3, 0.3), rng->Uniform(-0.2, 0.2), rng->Uniform(0.6, 0.9)});
  return Q;
}

TEST(ScaleFit, AllProtocolsRecoverAnExactScale) {
  Rng rng(1);
  const PointList Q = RandomCloud(&rng, 100);
  PointList P;
  for (const auto& q : Q) P.push_back(q / 3.7);
  for (const ScaleFit& f :
       {FitScaleRmse(P, Q), FitScaleSdDefSlam(P, Q, {}), FitScaleNrSlam(P, Q, {})}) {
    ASSERT_TRUE(f.ok);
    EXPECT_NEAR(f.scale, 3.7, 1e-12);
    EXPECT_LT(f.error_m, 1e-12);
  }
}

TEST(ScaleFit, ErrorsFollowEachProtocolsDefinition) {
  // Two points, errors known by hand: P = Q except one point 1 cm off in x.
  PointList Q = {{0, 0, 1}, {0.1, 0, 1}, {0, 0.1, 1}, {0.1, 0.1, 1}, {0.05, 0.05, 1}};
  PointList P = Q;
  P[4].x() += 0.01;
  const ScaleFit sd = FitScaleSdDefSlam(P, Q, {});
  ASSERT_TRUE(sd.ok);
  EXPECT_NEAR(sd.scale, 1.0, 1e-12);         // depth-only fit: z agree exactly
  EXPECT_NEAR(sd.error_m, 0.01 / 5, 1e-12);  // MEAN over all points
  const ScaleFit nr = FitScaleNrSlam(P, Q, {});
  ASSERT_TRUE(nr.ok);
  EXPECT_NEAR(nr.scale, 1.0, 1e-12);
}

TEST(ScaleFit, RobustProtocolsIgnoreGrossDepthOutliers) {
  Rng rng(2);
  const PointList Q = RandomCloud(&rng, 200);
  PointList P;
  for (size_t i = 0; i < Q.size(); ++i)
    P.push_back(Q[i] * (i % 5 == 0 ? 1.5 : 1.0) / 2.0);  // 20 % pushed back
  EXPECT_GT(std::abs(FitScaleRmse(P, Q).scale - 2.0), 0.1);
  EXPECT_NEAR(FitScaleSdDefSlam(P, Q, {}).scale, 2.0, 1e-9);
  EXPECT_NEAR(FitScaleNrSlam(P, Q, {}).scale, 2.0, 1e-9);
  EXPECT_LT(FitScaleNrSlam(P, Q, {}).error_m, 1e-9);  // the outliers are not kept
}

TEST(ScaleFit, DegenerateInputIsNotOk) {
  EXPECT_FALSE(FitScaleRmse({}, {}).ok);
  EXPECT_FALSE(FitScaleSdDefSlam({{0, 0, 1}}, {{0, 0, 1}}, {}).ok);
  EXPECT_FALSE(FitScaleNrSlam({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}},
                              {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}}, {})
                   .ok);
}

TEST(Sim3, UmeyamaRecoversASimilarity) {
  Rng rng(3);
  std::vector<Eigen::Vector3d> src, dst;
  Sim3 truth;
  truth.scale = 0.37;
  truth.R = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  truth.t = Eigen::Vector3d(0.5, -1, 2);
  for (int i = 0; i < 30; ++i) {
    src.push_back({rng.Gaussian(), rng.Gaussian(), rng.Gaussian()});
    dst.push_back(truth * src.back());
  }
  Sim3 s;
  ASSERT_TRUE(AlignUmeyama(src, dst, true, &s));
  EXPECT_NEAR(s.scale, 0.37, 1e-12);
  EXPECT_LT((s.R - truth.R).norm(), 1e-12);
  EXPECT_LT((s.t - truth.t).norm(), 1e-12);
  // Collinear points do not determine a rotation.
  std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_FALSE(AlignUmeyama(line, line, true, &s));
}

}  // namespace
}  // namespace sdslam
