// Relocalisation's parts on data whose answer is known: PnP with RANSAC on a known pose with
// outliers, the linking of keyframe features to points, and the candidates and matches of a
// moved view of a keyframe (every match checked against the known shift).
#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "slam/relocalization/relocaliser.h"
#include "tests/test_util.h"
#include "tests/vocabulary_util.h"

namespace sdslam {
namespace {

TEST(SolvePnpRansac, RecoversAKnownPoseAndItsInliersDespiteOutliers) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const Rigid3d T(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, -2, 0.5).normalized())),
      Eigen::Vector3d(0.04, -0.03, 0.25));
  std::vector<Eigen::Vector3d> world;
  std::vector<Eigen::Vector2d> xn;
  std::vector<bool> outlier;
  const double px = 1.0 / 512;  // a pixel at f = 512
  for (int i = 0; i < 120; ++i) {
    const Eigen::Vector3d pc(0.3 * u(rng), 0.2 * u(rng), 1.0 + 0.2 * u(rng));
    world.push_back(T.Inverse() * pc);
    Eigen::Vector2d x = pc.head<2>() / pc.z() + 0.3 * px * Eigen::Vector2d(u(rng), u(rng));
    const bool out = i % 3 == 0;  // a third: 20 to 60 pixels off
    if (out)
      x += (20 + 40 * std::abs(u(rng))) * px *
           Eigen::Vector2d(u(rng) > 0 ? 1 : -1, u(rng)).normalized();
    xn.push_back(x);
    outlier.push_back(out);
  }
  const PnpResult r = SolvePnpRansac(world, xn, 4 * px, 300, 12);
  ASSERT_TRUE(r.ok);
  EXPECT_LT((r.cam_from_world.translation - T.translation).norm(), 1e-3);
  EXPECT_LT(r.cam_from_world.rotation.angularDistance(T.rotation), 1e-3);
  EXPECT_EQ(r.inliers.size(), 80u);
  for (int i : r.inliers) EXPECT_FALSE(outlier[i]) << i;
  // Too few correspondences, or none consistent: not ok.
  EXPECT_FALSE(SolvePnpRansac({world.begin(), world.begin() + 5}, {xn.begin(), xn.begin() + 5},
                              4 * px, 100, 12)
                   .ok);
  std::vector<Eigen::Vector2d> noise;
  for (size_t i = 0; i < xn.size(); ++i) noise.emplace_back(0.5 * u(rng), 0.5 * u(rng));
  EXPECT_FALSE(SolvePnpRansac(world, noise, 1 * px, 300, 30).ok);
}

TEST(LinkFeaturesToPoints, TheClosestWithinReachEachOnce) {
  std::vector<cv::KeyPoint> kps = {cv::KeyPoint(100, 100, 31, 0, 0, 0),
                                   cv::KeyPoint(102, 100, 31, 0, 0, 0),
                                   cv::KeyPoint(200, 200, 31, 0, 0, 3),  // level 3: 1.2^3 reach
                                   cv::KeyPoint(300, 300, 31, 0, 0, 0)};
  const cv::Mat desc(4, 32, CV_8U, cv::Scalar(0));
  const OrbFeatures f(kps, desc, cv::Size(640, 480));
  const std::vector<std::pair<long, Eigen::Vector2d>> points = {
      {10, {101.5, 100}},  // closer to feature 1 (0.5) than to 0 (1.5)
      {11, {100.2, 100}},  // feature 0 (0.2)
      {12, {204.5, 200}},  // 4.5 from feature 2: within 3 x 1.728 = 5.18
      {13, {304, 300}}};   // 4 from feature 3 at level 0: beyond 3
  const std::vector<long> link = LinkFeaturesToPoints(f, points, 3, 1.2);
  EXPECT_EQ(link, (std::vector<long>{11, 10, 12, -1}));
}

cv::Mat Shift(const cv::Mat& img, double dx, double dy) {
  cv::Mat out;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(img, out, M, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TEST(Relocaliser, FindsTheKeyframeOfAMovedViewAndMatchesItsPointsCorrectly) {
  // 20 keyframes of different textures; each point is a keyframe feature (id = 1000 k + i).
  // The query is keyframe 7's image moved by (9, -6): the best candidate must be keyframe 7
  // and its matches must put each point where the shift says.
  RelocalisationOptions o;
  Relocaliser rel(testing::ShippedVocabulary(), o);
  std::vector<OrbFeatures> kf;
  for (int k = 0; k < 20; ++k) {
    kf.push_back(
        OrbFeatures::Extract(testing::BlurredNoise(640, 480, 300 + k, 2.5), cv::Mat(), o.orb));
    std::vector<long> link(kf.back().size());
    for (int i = 0; i < kf.back().size(); ++i) link[i] = 1000L * k + i;
    rel.AddKeyframe(k, kf.back(), link);
  }
  EXPECT_EQ(rel.size(), 20);
  const OrbFeatures q = OrbFeatures::Extract(
      Shift(testing::BlurredNoise(640, 480, 307, 2.5), 9, -6), cv::Mat(), o.orb);
  const std::vector<RelocalisationCandidate> c = rel.Candidates(q);
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c[0].keyframe, 7);
  EXPECT_LE(static_cast<int>(c.size()), o.max_candidates);
  int right = 0;
  for (const auto& [point, f] : c[0].matches) {
    ASSERT_EQ(point / 1000, 7);
    const Eigen::Vector2d expected =
        kf[7].uv(static_cast<int>(point % 1000)) + Eigen::Vector2d(9, -6);
    right += (q.uv(f) - expected).norm() < 3;
  }
  std::printf("  %zu matches to keyframe 7, %d where the shift puts them (score %.3f; next %.3f)\n",
              c[0].matches.size(), right, c[0].score, c.size() > 1 ? c[1].score : 0.0);
  EXPECT_GE(c[0].matches.size(), 100u);
  EXPECT_GE(right, 0.95 * c[0].matches.size());
  // An empty database, and a frame with no features: no candidate.
  Relocaliser empty(testing::ShippedVocabulary(), o);
  EXPECT_TRUE(empty.Candidates(q).empty());
  EXPECT_TRUE(rel.Candidates(OrbFeatures()).empty());
}

}  // namespace
}  // namespace sdslam
