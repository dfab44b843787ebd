// The bag-of-words vocabulary and the place database: clusters whose answer is known (noisy
// copies of prototypes), idf weights by their definition, scores against a brute-force L1
// computation, the file format's round trip and its errors, and place recognition on images.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include <opencv2/imgproc.hpp>

#include "slam/features/orb_matcher.h"
#include "slam/features/place_database.h"
#include "slam/features/vocabulary.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

cv::Mat RandomDescriptor(std::mt19937* rng) {
  cv::Mat d(1, 32, CV_8U);
  for (int b = 0; b < 32; ++b) d.at<uint8_t>(0, b) = static_cast<uint8_t>((*rng)() & 0xff);
  return d;
}

cv::Mat Flip(const cv::Mat& d, int bits, std::mt19937* rng) {
  cv::Mat out = d.clone();
  for (int i = 0; i < bits; ++i) {
    const int b = (*rng)() % 256;
    out.at<uint8_t>(0, b / 8) ^= 1 << (b % 8);
  }
  return out;
}

// `n` prototypes; image i holds noisy copies (up to 12 bits flipped) of the prototypes in
// `which[i]`, `copies` each.
struct Clusters {
  std::vector<cv::Mat> prototypes;
  std::vector<cv::Mat> images;
};
Clusters MakeClusters(int n, const std::vector<std::vector<int>>& which, int copies, int seed) {
  std::mt19937 rng(seed);
  Clusters c;
  for (int i = 0; i < n; ++i) c.prototypes.push_back(RandomDescriptor(&rng));
  for (const auto& w : which) {
    cv::Mat img;
    for (int p : w)
      for (int k = 0; k < copies; ++k) img.push_back(Flip(c.prototypes[p], rng() % 13, &rng));
    c.images.push_back(img);
  }
  return c;
}

TEST(Vocabulary, NoisyCopiesOfAPrototypeShareItsWordAndNoOther) {
  // 8 prototypes 128 bits apart on average, copies within 12 bits: one word each at k = 8.
  std::vector<std::vector<int>> which(8);
  for (int i = 0; i < 8; ++i) which[i] = {0, 1, 2, 3, 4, 5, 6, 7};
  const Clusters c = MakeClusters(8, which, 20, 3);
  VocabularyOptions o;
  o.branching = 8;
  o.depth = 1;
  const Vocabulary v = Vocabulary::Train(c.images, o);
  ASSERT_EQ(v.num_words(), 8);
  std::vector<int> word_of(8, -1);
  std::mt19937 rng(99);
  for (int p = 0; p < 8; ++p) {
    int node = 0;
    word_of[p] = v.WordOf(ToBinary(c.prototypes[p].ptr<uint8_t>(0)), 0, &node);
    for (int k = 0; k < 50; ++k) {
      const cv::Mat d = Flip(c.prototypes[p], 12, &rng);
      EXPECT_EQ(v.WordOf(ToBinary(d.ptr<uint8_t>(0)), 0, &node), word_of[p]);
    }
  }
  std::sort(word_of.begin(), word_of.end());
  EXPECT_EQ(std::unique(word_of.begin(), word_of.end()) - word_of.begin(), 8);
}

TEST(Vocabulary, WeightsAreInverseDocumentFrequencies) {
  // Prototype 0 in all 4 images (idf log 1 = 0), 1 in two (log 2), 2 and 3 in one (log 4).
  const Clusters c = MakeClusters(4, {{0, 1, 2}, {0, 1, 3}, {0}, {0}}, 10, 5);
  VocabularyOptions o;
  o.branching = 4;
  o.depth = 1;
  const Vocabulary v = Vocabulary::Train(c.images, o);
  ASSERT_EQ(v.num_words(), 4);
  const double expected[4] = {0, std::log(2.0), std::log(4.0), std::log(4.0)};
  for (int p = 0; p < 4; ++p) {
    int node = 0;
    const int w = v.WordOf(ToBinary(c.prototypes[p].ptr<uint8_t>(0)), 0, &node);
    EXPECT_NEAR(v.word_weight(w), expected[p], 1e-12) << "prototype " << p;
  }
  // An image's vector: tf x idf, L1-normalised; a word in every image counts for nothing.
  const BowVector b = v.Transform(c.images[0]);
  ASSERT_EQ(b.size(), 2u);  // words of prototypes 1 and 2 (0 has weight 0)
  double sum = 0;
  for (const auto& e : b) sum += e.second;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  int node = 0;
  const int w1 = v.WordOf(ToBinary(c.prototypes[1].ptr<uint8_t>(0)), 0, &node);
  const double ratio =
      b[0].first == w1 ? std::log(2.0) / std::log(4.0) : std::log(4.0) / std::log(2.0);
  EXPECT_NEAR(b[0].second / b[1].second, ratio, 1e-9);
}

TEST(Vocabulary, TreeHasAtMostBranchingToTheDepthWordsAndGroupsFeaturesByNode) {
  std::mt19937 rng(7);
  std::vector<cv::Mat> images(20);
  for (auto& im : images)
    for (int k = 0; k < 200; ++k) im.push_back(RandomDescriptor(&rng));
  VocabularyOptions o;
  o.branching = 5;
  o.depth = 3;
  const Vocabulary v = Vocabulary::Train(images, o);
  EXPECT_GT(v.num_words(), 100);
  EXPECT_LE(v.num_words(), 125);
  FeatureVector fv;
  const BowVector b = v.Transform(images[3], &fv, 2);
  int features = 0;
  for (const auto& [node, f] : fv) features += static_cast<int>(f.size());
  EXPECT_EQ(features, 200);
  EXPECT_LE(fv.size(), 5u);  // grouped at level 1: at most 5 nodes
  // Same input, same output: training is deterministic for a seed.
  const Vocabulary v2 = Vocabulary::Train(images, o);
  EXPECT_EQ(v2.Transform(images[3]), b);
}

TEST(Vocabulary, SavedAndLoadedGivesTheSameVectorsAndBadFilesAreNamed) {
  std::mt19937 rng(11);
  std::vector<cv::Mat> images(10);
  for (auto& im : images)
    for (int k = 0; k < 100; ++k) im.push_back(RandomDescriptor(&rng));
  VocabularyOptions o;
  o.branching = 4;
  o.depth = 3;
  const Vocabulary v = Vocabulary::Train(images, o);
  testing::TempDir dir;
  const std::string path = dir.path() + "/voc.bin";
  ASSERT_TRUE(v.Save(path).ok());
  Vocabulary back;
  const Status st = Vocabulary::Load(path, &back);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(back.num_words(), v.num_words());
  for (const auto& im : images) EXPECT_EQ(back.Transform(im), v.Transform(im));

  // Truncated, and not a vocabulary at all: errors that name the file.
  const std::string bytes = testing::ReadAll(path);
  ASSERT_FALSE(bytes.empty());
  const std::string cut = dir.path() + "/cut.bin";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 7);
  Status bad = Vocabulary::Load(cut, &back);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("cut.bin"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("does not match"), std::string::npos) << bad.message();
  const std::string junk = dir.path() + "/junk.bin";
  std::ofstream(junk) << "hello, this is not a vocabulary at all";
  bad = Vocabulary::Load(junk, &back);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("junk.bin"), std::string::npos);
  bad = Vocabulary::Load(dir.path() + "/missing.bin", &back);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("missing.bin"), std::string::npos);
}

// Dense L1 score of two sparse vectors: 1 - |a - b|_1 / 2.
double BruteForceScore(const BowVector& a, const BowVector& b, int words) {
  std::vector<double> x(words, 0), y(words, 0);
  for (const auto& [w, v] : a) x[w] = v;
  for (const auto& [w, v] : b) y[w] = v;
  double l1 = 0;
  for (int w = 0; w < words; ++w) l1 += std::abs(x[w] - y[w]);
  return 1 - 0.5 * l1;
}

TEST(PlaceDatabase, ScoresMatchABruteForceL1AndAnEntryRanksItselfFirst) {
  std::mt19937 rng(13);
  std::vector<cv::Mat> images(30);
  for (auto& im : images)
    for (int k = 0; k < 300; ++k) im.push_back(RandomDescriptor(&rng));
  VocabularyOptions o;
  o.branching = 6;
  o.depth = 3;
  const Vocabulary v = Vocabulary::Train(images, o);
  PlaceDatabase db;
  std::vector<BowVector> vecs;
  for (const auto& im : images) {
    vecs.push_back(v.Transform(im));
    EXPECT_EQ(db.Add(vecs.back()), static_cast<int>(vecs.size()) - 1);
  }
  for (int q = 0; q < 30; q += 7) {
    const std::vector<PlaceMatch> r = db.Query(vecs[q], 0);
    ASSERT_FALSE(r.empty());
    EXPECT_EQ(r[0].entry, q);
    EXPECT_NEAR(r[0].score, 1.0, 1e-9);
    for (const PlaceMatch& m : r) {
      EXPECT_NEAR(m.score, BruteForceScore(vecs[q], vecs[m.entry], v.num_words()), 1e-9);
      EXPECT_NEAR(m.score, BowScore(vecs[q], vecs[m.entry]), 1e-12);
    }
    for (size_t i = 1; i < r.size(); ++i) EXPECT_GE(r[i - 1].score, r[i].score);
  }
  EXPECT_EQ(db.Query(vecs[0], 3).size(), 3u);
  EXPECT_TRUE(db.Query(BowVector(), 0).empty());
}

TEST(PlaceDatabase, RecognisesAMovedViewOfAnImageAndNotAnUnrelatedOne) {
  // 12 textures of the same statistics (blurred noise: the hardest case, every image alike);
  // the vocabulary learnt on 40 others. The query is texture 5 shifted, then also rotated and
  // scaled: it must rank texture 5 first, above the second best and an unrelated texture by a
  // margin (2x for the shift, 1.2x rotated by up to 10 degrees and scaled by 1.1; measured
  // 0.37 / 0.15 and 0.21 / 0.16 with 10^4 words).
  OrbOptions orb;
  auto features = [&](const cv::Mat& img) { return OrbFeatures::Extract(img, cv::Mat(), orb); };
  auto descriptors = [&](const cv::Mat& img) {
    const OrbFeatures f = features(img);
    cv::Mat d;
    for (int i = 0; i < f.size(); ++i) d.push_back(f.descriptor(i));
    return d;
  };
  std::vector<cv::Mat> training;
  for (int s = 100; s < 140; ++s)
    training.push_back(descriptors(testing::BlurredNoise(640, 480, s, 2.5)));
  VocabularyOptions o;  // 10^4 words
  const Vocabulary v = Vocabulary::Train(training, o);
  PlaceDatabase db;
  std::vector<cv::Mat> textures;
  for (int s = 0; s < 12; ++s) {
    textures.push_back(testing::BlurredNoise(640, 480, s, 2.5));
    db.Add(v.Transform(descriptors(textures.back())));
  }
  // A view moved by `angle` degrees, `scale` and a shift.
  auto moved = [&](double angle, double scale) {
    cv::Mat out;
    cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(320, 240), angle, scale);
    M.at<double>(0, 2) += 15;
    M.at<double>(1, 2) -= 10;
    cv::warpAffine(textures[5], out, M, textures[5].size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return out;
  };
  const double unrelated =
      db.Query(v.Transform(descriptors(testing::BlurredNoise(640, 480, 77, 2.5))), 1).at(0).score;
  struct Case {
    double angle, scale, margin;
  };
  for (const Case& c : {Case{0, 1, 2.0}, Case{5, 1.05, 1.2}, Case{10, 1.1, 1.2}}) {
    const std::vector<PlaceMatch> r =
        db.Query(v.Transform(descriptors(moved(c.angle, c.scale))), 0);
    ASSERT_GE(r.size(), 2u);
    EXPECT_EQ(r[0].entry, 5) << "rotated by " << c.angle << " degrees, scaled by " << c.scale;
    EXPECT_GT(r[0].score, c.margin * r[1].score) << c.angle << " degrees";
    EXPECT_GT(r[0].score, c.margin * unrelated) << c.angle << " degrees";
  }
}

}  // namespace
}  // namespace sdslam
