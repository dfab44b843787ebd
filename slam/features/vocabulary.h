// A bag-of-words vocabulary of binary (ORB) descriptors for place recognition (paper III-C,
// after Galvez-Lopez and Tardos, "Bags of binary words", TRO 2012, the DBoW2 library that
// ORB-SLAM and DefSLAM use): a tree of `branching`^`depth` leaves made by hierarchical
// k-majority clustering (k-means++ seeding, Hamming distance, bitwise-majority centres); the
// leaves are the words, weighted by their inverse document frequency over the training images.
// An image's descriptors become a bag-of-words vector (TF-IDF, L1-normalised) and a feature
// vector (its features grouped by their node `levels_up` above the words, for matching).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/status.h"

namespace sdslam {

// A 256-bit descriptor (ORB's 32 bytes) as four words, for popcount distances.
using BinaryDescriptor = std::array<uint64_t, 4>;
BinaryDescriptor ToBinary(const uint8_t* bytes32);
inline int Hamming(const BinaryDescriptor& a, const BinaryDescriptor& b) {
  return __builtin_popcountll(a[0] ^ b[0]) + __builtin_popcountll(a[1] ^ b[1]) +
         __builtin_popcountll(a[2] ^ b[2]) + __builtin_popcountll(a[3] ^ b[3]);
}

// Sparse, sorted by word id; entries > 0 summing to 1 (or empty: no known word).
using BowVector = std::vector<std::pair<int, double>>;
// Node id (at the feature-vector level) -> the image's feature indices under it, sorted by node.
using FeatureVector = std::vector<std::pair<int, std::vector<int>>>;

// The L1 similarity of DBoW2: 1 - |a - b|_1 / 2 for L1-normalised vectors, in [0, 1]
// (1: the same words in the same proportions; 0: no word in common).
double BowScore(const BowVector& a, const BowVector& b);

struct VocabularyOptions {
  int branching = 10;       // k, children per node, in [2, 64]
  int depth = 4;            // levels below the root, in [1, 8]: at most k^depth words
  int max_iterations = 10;  // k-majority iterations per node, >= 1
  uint64_t seed = 1;        // k-means++ seeding
  bool Check(std::string* why) const;
};

class Vocabulary {
 public:
  // Clusters the descriptors of the training images (one CV_8U N x 32 matrix per image).
  static Vocabulary Train(const std::vector<cv::Mat>& images, const VocabularyOptions& options);
  // The binary file format (docs/formats.md); errors name the file and the problem.
  Status Save(const std::string& path) const;
  static Status Load(const std::string& path, Vocabulary* out);

  bool empty() const { return words_.empty(); }
  int num_words() const { return static_cast<int>(words_.size()); }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  int branching() const { return branching_; }
  int depth() const { return depth_; }
  double word_weight(int word) const { return nodes_[words_[word]].weight; }

  // The word of one descriptor, and the node `levels_up` levels above it (its ancestor at
  // depth max(0, depth - levels_up): the feature vector's grouping).
  int WordOf(const BinaryDescriptor& d, int levels_up, int* node) const;
  // Descriptors: CV_8U N x 32. `fv` may be null.
  BowVector Transform(const cv::Mat& descriptors, FeatureVector* fv = nullptr,
                      int levels_up = 2) const;

 private:
  struct Node {
    int parent = -1;
    int level = 0;  // 0: root
    std::vector<int> children;
    BinaryDescriptor centre{};
    double weight = 0;  // words: idf; 0 for a word no training image had
    int word = -1;      // leaves: the word id
  };
  void Cluster(int node, const std::vector<int>& members, const std::vector<BinaryDescriptor>& all,
               const VocabularyOptions& o, uint64_t* rng_state);
  void NumberWords();
  std::vector<Node> nodes_;
  std::vector<int> words_;  // word id -> node
  int branching_ = 0, depth_ = 0;
};

}  // namespace sdslam
