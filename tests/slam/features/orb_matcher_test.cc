// ORB features and matching by projection (the DefSLAM baseline's association), on images
// whose motion is known exactly, and on hand-made descriptors for each test of the matcher.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "slam/features/orb_matcher.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

// Blurred noise, 640 x 480: corners everywhere.
cv::Mat Texture() { return testing::BlurredNoise(640, 480, 11, 2.0); }

// `img` moved by (dx, dy) whole pixels (the scene moved right by dx, down by dy).
cv::Mat Shifted(const cv::Mat& img, int dx, int dy) {
  cv::Mat out;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(img, out, M, img.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
  return out;
}

cv::Mat Descriptor(uint8_t fill, int flipped_bits = 0) {
  cv::Mat d(1, 32, CV_8U, cv::Scalar(fill));
  for (int b = 0; b < flipped_bits; ++b) d.at<uint8_t>(0, b / 8) ^= 1 << (b % 8);
  return d;
}

OrbFeatures Hand(const std::vector<std::pair<cv::Point2f, cv::Mat>>& f,
                 const std::vector<float>& angles = {}) {
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  for (size_t i = 0; i < f.size(); ++i) {
    kps.emplace_back(f[i].first, 31.f, angles.empty() ? 0.f : angles[i]);
    desc.push_back(f[i].second);
  }
  return OrbFeatures(kps, desc, cv::Size(640, 480));
}

TEST(OrbMatcher, FindsTheShiftedFeaturesFromAPredictionOffByPixels) {
  const cv::Mat a = Texture(), b = Shifted(a, 9, -6);
  OrbOptions oo;
  const OrbFeatures fa = OrbFeatures::Extract(a, cv::Mat(), oo);
  const OrbFeatures fb = OrbFeatures::Extract(b, cv::Mat(), oo);
  ASSERT_GT(fa.size(), 500);
  std::vector<ProjectionQuery> q;
  for (int i = 0; i < fa.size(); ++i)
    q.push_back({fa.uv(i) + Eigen::Vector2d(4, -2), fa.descriptor(i), fa.keypoint(i).angle});
  const std::vector<int> m = MatchByProjection(fb, q, 20, OrbMatchOptions(), nullptr);
  int matched = 0, wrong = 0;
  for (size_t k = 0; k < q.size(); ++k) {
    if (m[k] < 0) continue;
    ++matched;
    // Keypoints of pyramid level l are found on a grid 1.2^l pixels wide.
    const double tol = 1.5 * std::pow(1.2, fb.keypoint(m[k]).octave);
    wrong += (fb.uv(m[k]) - (fa.uv(k) + Eigen::Vector2d(9, -6))).norm() > tol;
  }
  // Features at the border of the moved image are lost; most of the others are found.
  EXPECT_GT(matched, 0.6 * fa.size());
  EXPECT_LT(wrong, 0.02 * matched) << matched << " matched";
  // The window matters: a radius smaller than the prediction's error (~9.8 px) finds none right.
  const std::vector<int> small = MatchByProjection(fb, q, 3, OrbMatchOptions(), nullptr);
  int right_small = 0;
  for (size_t k = 0; k < q.size(); ++k)
    right_small +=
        small[k] >= 0 && (fb.uv(small[k]) - (fa.uv(k) + Eigen::Vector2d(9, -6))).norm() <= 1.5;
  EXPECT_EQ(right_small, 0);
}

TEST(OrbMatcher, MaskedPixelsHaveNoFeatures) {
  const cv::Mat a = Texture();
  cv::Mat mask = cv::Mat::zeros(a.size(), CV_8UC1);
  mask(cv::Rect(0, 0, 320, 480)).setTo(255);
  const OrbFeatures f = OrbFeatures::Extract(a, mask, OrbOptions());
  ASSERT_GT(f.size(), 100);
  for (int i = 0; i < f.size(); ++i) EXPECT_GE(f.uv(i).x(), 320) << i;
}

// A pyramid deeper than the image: OpenCV's ORB asserts on a level of less than a pixel (the
// run aborted with scale_factor 4 on a 160 x 120 sequence); the extractor stops at the levels the
// image has room for, and a normal image keeps all of them.
TEST(OrbMatcher, APyramidDeeperThanTheImageStopsAtItsLastPixel) {
  OrbOptions o;
  EXPECT_EQ(UsableOrbLevels({640, 480}, o), 8);
  o.scale_factor = 2;
  o.levels = 16;
  EXPECT_EQ(UsableOrbLevels({160, 120}, o), 7);  // 120 / 2^6 = 1.9 px, 120 / 2^7 = 0.94
  EXPECT_EQ(UsableOrbLevels({1, 1}, o), 1);
  cv::Mat small;
  cv::resize(Texture(), small, {160, 120}, 0, 0, cv::INTER_AREA);
  const OrbFeatures f = OrbFeatures::Extract(small, cv::Mat(), o);
  EXPECT_GT(f.size(), 10);
  for (int i = 0; i < f.size(); ++i) EXPECT_LT(f.keypoint(i).octave, 7) << i;
  std::string why;
  o.scale_factor = 4;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("scale_factor must be in (1, 2]"), std::string::npos) << why;
  o.scale_factor = 1.2;
  o.levels = 100;
  EXPECT_FALSE(o.Check(&why));
}

// One level, 4 features over a 2 x 2 grid: ten strong corners in the top-left cell and one weak
// one in each other cell. OpenCV's rule would keep four of the ten; the spread keeps the best of
// the ten and the three others.
TEST(OrbMatcher, SpreadKeepsTheBestOfEachCellFirst) {
  std::vector<cv::KeyPoint> kps;
  for (int i = 0; i < 10; ++i) kps.emplace_back(cv::Point2f(10.f + i, 10.f), 31.f, 0.f, 100.f + i);
  kps.emplace_back(cv::Point2f(300.f, 10.f), 31.f, 0.f, 1.f);   // top right
  kps.emplace_back(cv::Point2f(10.f, 200.f), 31.f, 0.f, 2.f);   // bottom left
  kps.emplace_back(cv::Point2f(300.f, 200.f), 31.f, 0.f, 3.f);  // bottom right
  OrbOptions o;
  o.levels = 1;
  o.features = 4;
  std::vector<int> keep = SpreadKeypoints(kps, cv::Size(400, 300), o);
  EXPECT_EQ(keep, (std::vector<int>{9, 10, 11, 12}));
  // Asked for 6: a second round takes the next best of the crowded cell.
  o.features = 6;
  keep = SpreadKeypoints(kps, cv::Size(400, 300), o);
  EXPECT_EQ(keep, (std::vector<int>{7, 8, 9, 10, 11, 12}));
  // Levels get ORB-SLAM's geometric shares: with 2 levels and scale 2, 2/3 and 1/3.
  for (auto& k : kps) k.octave = 1;
  o.levels = 2;
  o.scale_factor = 2;
  o.features = 6;
  keep = SpreadKeypoints(kps, cv::Size(400, 300), o);
  EXPECT_EQ(keep.size(), 2u);  // level 1's share; level 0 has no corner
}

// A texture strong on the left and faint on the right: OpenCV's ORB keeps the strongest corners,
// nearly all on the left; spread, the right half gets its share of the image.
TEST(OrbMatcher, SpreadFeaturesCoverTheFaintHalf) {
  cv::Mat img = Texture().clone();
  cv::Mat right = img(cv::Rect(320, 0, 320, 480));
  right.convertTo(right, CV_8U, 0.25, 96);
  auto right_share = [&](const OrbFeatures& f) {
    int n = 0;
    for (int i = 0; i < f.size(); ++i) n += f.uv(i).x() >= 320;
    return static_cast<double>(n) / f.size();
  };
  OrbOptions o;
  const OrbFeatures plain = OrbFeatures::Extract(img, cv::Mat(), o);
  o.spread_candidates = 5;
  const OrbFeatures spread = OrbFeatures::Extract(img, cv::Mat(), o);
  EXPECT_LE(spread.size(), o.features);
  EXPECT_GE(spread.size(), o.features * 9 / 10);
  EXPECT_LT(right_share(plain), 0.15)
      << "the right half must be faint for the test to mean anything";
  EXPECT_GT(right_share(spread), 0.3);
  std::string why;
  o.spread_candidates = 0;
  EXPECT_FALSE(o.Check(&why));
}

// A faint texture: FAST 20 finds few corners, the second pass at FAST 7 finds the rest.
TEST(OrbMatcher, LowContrastFallsBackToTheLowerThreshold) {
  cv::Mat faint;
  Texture().convertTo(faint, CV_8U, 0.12, 110);
  OrbOptions o;
  o.min_fast_threshold = o.fast_threshold;
  const int high = OrbFeatures::Extract(faint, cv::Mat(), o).size();
  o.min_fast_threshold = 7;
  const int both = OrbFeatures::Extract(faint, cv::Mat(), o).size();
  EXPECT_LT(2 * high, o.features) << "the image must be faint for the test to mean anything";
  EXPECT_GT(both, 2 * high);
  EXPECT_GE(2 * both, o.features);
}

TEST(OrbMatcher, DistanceAndRatioTests) {
  // Query descriptor 0x00; features at 10 bits (close), 11 bits (close too: ambiguous), 120 bits.
  const OrbFeatures f = Hand({{{100, 100}, Descriptor(0, 10)},
                              {{105, 100}, Descriptor(0, 11)},
                              {{300, 300}, Descriptor(0, 120)},
                              {{310, 300}, Descriptor(0, 200)}});
  OrbMatchOptions o;
  o.check_orientation = false;
  // Ambiguous: 10 >= 0.9 x 11.
  EXPECT_EQ(MatchByProjection(f, {{{102, 100}, Descriptor(0), -1}}, 20, o, nullptr)[0], -1);
  o.ratio = 0.95;  // 10 < 0.95 x 11 = 10.45
  EXPECT_EQ(MatchByProjection(f, {{{102, 100}, Descriptor(0), -1}}, 20, o, nullptr)[0], 0);
  // A window around the first only: no second best, the distance test alone.
  EXPECT_EQ(MatchByProjection(f, {{{98, 100}, Descriptor(0), -1}}, 4, o, nullptr)[0], 0);
  // 120 bits is above max_distance 100, even alone in its window.
  EXPECT_EQ(MatchByProjection(f, {{{300, 300}, Descriptor(0), -1}}, 5, o, nullptr)[0], -1);
  o.max_distance = 128;
  EXPECT_EQ(MatchByProjection(f, {{{300, 300}, Descriptor(0), -1}}, 5, o, nullptr)[0], 2);
  // Nothing in the window.
  EXPECT_EQ(MatchByProjection(f, {{{500, 50}, Descriptor(0), -1}}, 20, o, nullptr)[0], -1);
}

TEST(OrbMatcher, AFeatureGoesToTheCloserDescriptorAndTakenOnesAreSkipped) {
  const OrbFeatures f = Hand({{{100, 100}, Descriptor(0)}, {{400, 100}, Descriptor(0xff)}});
  OrbMatchOptions o;
  o.check_orientation = false;
  const std::vector<ProjectionQuery> q = {{{101, 100}, Descriptor(0, 20), -1},
                                          {{99, 100}, Descriptor(0, 5), -1}};
  std::vector<char> taken(f.size(), 0);
  const std::vector<int> m = MatchByProjection(f, q, 10, o, &taken);
  EXPECT_EQ(m[0], -1);
  EXPECT_EQ(m[1], 0);
  EXPECT_EQ(taken[0], 1);
  EXPECT_EQ(taken[1], 0);
  // Feature 0 is taken now: a second search does not give it again.
  EXPECT_EQ(MatchByProjection(f, {q[1]}, 10, o, &taken)[0], -1);
}

TEST(OrbMatcher, RotationHistogramDropsMatchesThatTurnAgainstTheOthers) {
  // Twelve features turned by 30 degrees from their queries, one by 180.
  std::vector<std::pair<cv::Point2f, cv::Mat>> f;
  std::vector<float> angles;
  std::vector<ProjectionQuery> q;
  for (int i = 0; i < 13; ++i) {
    const cv::Point2f at(40.f + 40 * i, 200);
    f.push_back({at, Descriptor(static_cast<uint8_t>(i * 17))});
    angles.push_back(i == 12 ? 190.f : 40.f);
    q.push_back({{at.x, at.y}, Descriptor(static_cast<uint8_t>(i * 17)), 10.f});
  }
  const OrbFeatures feats = Hand(f, angles);
  OrbMatchOptions o;
  std::vector<int> m = MatchByProjection(feats, q, 5, o, nullptr);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(m[i], i);
  EXPECT_EQ(m[12], -1) << "the 180-degree turn is outside the main bins";
  o.check_orientation = false;
  m = MatchByProjection(feats, q, 5, o, nullptr);
  EXPECT_EQ(m[12], 12);
}

TEST(OrbMatcher, DistinctiveDescriptorHasTheSmallestMedianDistance) {
  // Brute force over four observations: 0 bits, 4 bits, 6 bits (from 0), and 128 bits.
  const std::vector<cv::Mat> d = {Descriptor(0), Descriptor(0, 4), Descriptor(0, 6),
                                  Descriptor(0, 128)};
  int best = -1, best_median = 1000;
  for (size_t i = 0; i < d.size(); ++i) {
    std::vector<int> dist;
    for (size_t j = 0; j < d.size(); ++j)
      if (j != i) dist.push_back(HammingDistance(d[i], d[j]));
    std::sort(dist.begin(), dist.end());
    if (dist[1] < best_median) {
      best_median = dist[1];
      best = static_cast<int>(i);
    }
  }
  EXPECT_EQ(HammingDistance(DistinctiveDescriptor(d), d[best]), 0);
  EXPECT_EQ(best, 1) << "4 bits: 2 and 4 from its neighbours";
  EXPECT_EQ(HammingDistance(d[0], d[3]), 128);
  EXPECT_TRUE(DistinctiveDescriptor({}).empty());
}

TEST(OrbMatcher, WindowQueriesAgreeWithBruteForce) {
  const OrbFeatures f = OrbFeatures::Extract(Texture(), cv::Mat(), OrbOptions());
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(320, 240), Eigen::Vector2d(3, 5),
                                   Eigen::Vector2d(639, 479), Eigen::Vector2d(100.5, 300.25)}) {
    for (double r : {4.0, 20.0, 25.0}) {
      std::vector<int> got = f.InWindow(c, r), want;
      for (int i = 0; i < f.size(); ++i)
        if ((f.uv(i) - c).norm() <= r) want.push_back(i);
      std::sort(got.begin(), got.end());
      EXPECT_EQ(got, want) << c.transpose() << " r " << r;
    }
  }
}

}  // namespace
}  // namespace sdslam
