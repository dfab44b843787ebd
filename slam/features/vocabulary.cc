#include "slam/features/vocabulary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/check.h"

namespace sdslam {

namespace {

// splitmix64: a small, seeded, platform-independent generator (std:: distributions are not
// the same on every standard library, and the vocabulary must train the same everywhere).
uint64_t Next(uint64_t* s) {
  uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
double Uniform(uint64_t* s) { return (Next(s) >> 11) * (1.0 / 9007199254740992.0); }

// The bitwise majority of the members (ties to 0): the k-majority centre.
BinaryDescriptor Majority(const std::vector<int>& members,
                          const std::vector<BinaryDescriptor>& all) {
  int count[256] = {0};
  for (int i : members)
    for (int w = 0; w < 4; ++w) {
      uint64_t x = all[i][w];
      while (x) {
        const int b = __builtin_ctzll(x);
        ++count[w * 64 + b];
        x &= x - 1;
      }
    }
  BinaryDescriptor c{};
  const int half = static_cast<int>(members.size());
  for (int b = 0; b < 256; ++b)
    if (2 * count[b] > half) c[b / 64] |= uint64_t{1} << (b % 64);
  return c;
}

constexpr char kMagic[8] = {'S', 'D', 'V', 'O', 'C', 'A', 'B', '1'};
constexpr int kNodeBytes = 4 + 8 + 1 + 32;  // parent, weight, is-word, centre

void Put(std::string* s, const void* p, size_t n) { s->append(static_cast<const char*>(p), n); }

}  // namespace

BinaryDescriptor ToBinary(const uint8_t* bytes32) {
  BinaryDescriptor d;
  std::memcpy(d.data(), bytes32, 32);
  return d;
}

double BowScore(const BowVector& a, const BowVector& b) {
  // For non-negative vectors summing to 1: 1 - |a - b|_1 / 2 = sum over shared words of
  // min(a_w, b_w).
  double s = 0;
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i].first < b[j].first) {
      ++i;
    } else if (b[j].first < a[i].first) {
      ++j;
    } else {
      s += std::min(a[i].second, b[j].second);
      ++i;
      ++j;
    }
  }
  return s;
}

bool VocabularyOptions::Check(std::string* why) const {
  return CheckOption(branching >= 2 && branching <= 64, "branching must be in [2, 64]", why) &&
         CheckOption(depth >= 1 && depth <= 8, "depth must be in [1, 8]", why) &&
         CheckOption(max_iterations >= 1, "max_iterations must be >= 1", why);
}

void Vocabulary::Cluster(int node, const std::vector<int>& members,
                         const std::vector<BinaryDescriptor>& all, const VocabularyOptions& o,
                         uint64_t* rng) {
  const int level = nodes_[node].level;
  if (level >= o.depth || members.empty()) return;
  const int k = o.branching;
  std::vector<BinaryDescriptor> centres;
  std::vector<std::vector<int>> groups;
  if (static_cast<int>(members.size()) <= k) {
    // As many children as descriptors, one each.
    for (int i : members) {
      centres.push_back(all[i]);
      groups.push_back({i});
    }
  } else {
    // k-means++ seeding: each next centre drawn with probability proportional to the
    // squared distance to the nearest centre so far.
    centres.push_back(all[members[Next(rng) % members.size()]]);
    std::vector<double> d2(members.size(), std::numeric_limits<double>::infinity());
    while (static_cast<int>(centres.size()) < k) {
      double total = 0;
      for (size_t m = 0; m < members.size(); ++m) {
        const double d = Hamming(all[members[m]], centres.back());
        d2[m] = std::min(d2[m], d * d);
        total += d2[m];
      }
      if (total <= 0) break;  // every member equals a centre
      double r = Uniform(rng) * total;
      size_t pick = members.size() - 1;
      for (size_t m = 0; m < members.size(); ++m) {
        r -= d2[m];
        if (r <= 0 && d2[m] > 0) {
          pick = m;
          break;
        }
      }
      centres.push_back(all[members[pick]]);
    }
    std::vector<int> assign(members.size(), -1);
    for (int it = 0; it < o.max_iterations; ++it) {
      bool changed = false;
      for (size_t m = 0; m < members.size(); ++m) {
        int best = 0, best_d = 257;
        for (size_t c = 0; c < centres.size(); ++c) {
          const int d = Hamming(all[members[m]], centres[c]);
          if (d < best_d) {
            best_d = d;
            best = static_cast<int>(c);
          }
        }
        if (assign[m] != best) {
          assign[m] = best;
          changed = true;
        }
      }
      groups.assign(centres.size(), {});
      for (size_t m = 0; m < members.size(); ++m) groups[assign[m]].push_back(members[m]);
      if (!changed) break;
      for (size_t c = 0; c < centres.size(); ++c)
        if (!groups[c].empty()) centres[c] = Majority(groups[c], all);
    }
    // Empty clusters make no child.
    std::vector<BinaryDescriptor> kept_centres;
    std::vector<std::vector<int>> kept;
    for (size_t c = 0; c < centres.size(); ++c)
      if (!groups[c].empty()) {
        kept_centres.push_back(centres[c]);
        kept.push_back(std::move(groups[c]));
      }
    centres.swap(kept_centres);
    groups.swap(kept);
  }
  for (size_t c = 0; c < centres.size(); ++c) {
    Node child;
    child.parent = node;
    child.level = level + 1;
    child.centre = centres[c];
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(child);
    nodes_[node].children.push_back(id);
  }
  const std::vector<int> children = nodes_[node].children;
  for (size_t c = 0; c < children.size(); ++c) {
    // A group that could not be split further (all members equal) stays a leaf.
    if (groups[c].size() <= 1) continue;
    bool all_equal = true;
    for (int i : groups[c]) all_equal = all_equal && all[i] == all[groups[c][0]];
    if (all_equal) continue;
    Cluster(children[c], groups[c], all, o, rng);
  }
}

void Vocabulary::NumberWords() {
  words_.clear();
  for (size_t n = 1; n < nodes_.size(); ++n)
    if (nodes_[n].children.empty()) {
      nodes_[n].word = static_cast<int>(words_.size());
      words_.push_back(static_cast<int>(n));
    }
}

Vocabulary Vocabulary::Train(const std::vector<cv::Mat>& images, const VocabularyOptions& o) {
  std::string why;
  SDSLAM_CHECK_MSG(o.Check(&why), "invalid VocabularyOptions: " + why);
  std::vector<BinaryDescriptor> all;
  for (const cv::Mat& d : images) {
    SDSLAM_CHECK_MSG(d.empty() || (d.type() == CV_8UC1 && d.cols == 32),
                     "descriptors must be CV_8U rows of 32 bytes");
    for (int r = 0; r < d.rows; ++r) all.push_back(ToBinary(d.ptr<uint8_t>(r)));
  }
  Vocabulary v;
  v.branching_ = o.branching;
  v.depth_ = o.depth;
  v.nodes_.push_back(Node());  // the root
  std::vector<int> members(all.size());
  for (size_t i = 0; i < all.size(); ++i) members[i] = static_cast<int>(i);
  uint64_t rng = o.seed;
  v.Cluster(0, members, all, o, &rng);
  v.NumberWords();
  // Inverse document frequency: log(N / n_w), n_w the training images with word w.
  std::vector<int> images_with(v.words_.size(), 0);
  std::vector<int> last_image(v.words_.size(), -1);
  int n_images = 0;
  for (size_t im = 0; im < images.size(); ++im) {
    if (images[im].empty()) continue;
    ++n_images;
    for (int r = 0; r < images[im].rows; ++r) {
      int node = 0;
      const int w = v.WordOf(ToBinary(images[im].ptr<uint8_t>(r)), 0, &node);
      if (w >= 0 && last_image[w] != static_cast<int>(im)) {
        last_image[w] = static_cast<int>(im);
        ++images_with[w];
      }
    }
  }
  for (size_t w = 0; w < v.words_.size(); ++w)
    v.nodes_[v.words_[w]].weight =
        images_with[w] > 0 ? std::log(static_cast<double>(n_images) / images_with[w]) : 0;
  return v;
}

int Vocabulary::WordOf(const BinaryDescriptor& d, int levels_up, int* node) const {
  if (words_.empty()) {
    *node = -1;
    return -1;
  }
  const int group_level = std::max(0, depth_ - levels_up);
  int n = 0;
  *node = 0;
  while (!nodes_[n].children.empty()) {
    int best = nodes_[n].children[0], best_d = 257;
    for (int c : nodes_[n].children) {
      const int dist = Hamming(d, nodes_[c].centre);
      if (dist < best_d) {
        best_d = dist;
        best = c;
      }
    }
    n = best;
    if (nodes_[n].level <= group_level) *node = n;
  }
  return nodes_[n].word;
}

BowVector Vocabulary::Transform(const cv::Mat& descriptors, FeatureVector* fv,
                                int levels_up) const {
  BowVector v;
  if (fv) fv->clear();
  if (descriptors.empty() || words_.empty()) return v;
  SDSLAM_CHECK_MSG(descriptors.type() == CV_8UC1 && descriptors.cols == 32,
                   "descriptors must be CV_8U rows of 32 bytes");
  std::vector<std::pair<int, double>> raw;
  std::vector<std::pair<int, int>> by_node;
  for (int r = 0; r < descriptors.rows; ++r) {
    int node = 0;
    const int w = WordOf(ToBinary(descriptors.ptr<uint8_t>(r)), levels_up, &node);
    if (w < 0) continue;
    const double weight = nodes_[words_[w]].weight;
    if (weight > 0) raw.emplace_back(w, weight);
    if (fv) by_node.emplace_back(node, r);
  }
  std::sort(raw.begin(), raw.end());
  double total = 0;
  for (const auto& [w, x] : raw) {
    if (!v.empty() && v.back().first == w)
      v.back().second += x;
    else
      v.emplace_back(w, x);
    total += x;
  }
  if (total > 0)
    for (auto& e : v) e.second /= total;
  if (fv) {
    std::sort(by_node.begin(), by_node.end());
    for (const auto& [node, f] : by_node) {
      if (fv->empty() || fv->back().first != node) fv->emplace_back(node, std::vector<int>());
      fv->back().second.push_back(f);
    }
  }
  return v;
}

Status Vocabulary::Save(const std::string& path) const {
  std::string s;
  Put(&s, kMagic, 8);
  const int32_t header[3] = {branching_, depth_, static_cast<int32_t>(nodes_.size())};
  Put(&s, header, sizeof header);
  for (const Node& n : nodes_) {
    const int32_t parent = n.parent;
    const double weight = n.weight;
    const uint8_t is_word = n.word >= 0 ? 1 : 0;
    Put(&s, &parent, 4);
    Put(&s, &weight, 8);
    Put(&s, &is_word, 1);
    Put(&s, n.centre.data(), 32);
  }
  // Written completely or not at all: to "<path>.tmp", renamed onto `path`. (slam/ does not
  // use io/, so the few lines are here.)
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(s.data(), static_cast<std::streamsize>(s.size()));
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      return Status::Error(path + ": cannot write");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return Status::Error(path + ": cannot rename " + tmp + " onto it");
  }
  return Status::Ok();
}

Status Vocabulary::Load(const std::string& path, Vocabulary* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::Error(path + ": missing or unreadable");
  std::stringstream buffer;
  buffer << f.rdbuf();
  const std::string s = buffer.str();
  auto bad = [&](const std::string& what) {
    return Status::Error(path + ": not an sdslam vocabulary (" + what + ")");
  };
  if (s.size() < 20 || std::memcmp(s.data(), kMagic, 8) != 0) return bad("bad header");
  int32_t header[3];
  std::memcpy(header, s.data() + 8, sizeof header);
  const int32_t k = header[0], depth = header[1], n_nodes = header[2];
  if (k < 2 || k > 64 || depth < 1 || depth > 8) return bad("branching or depth out of range");
  if (n_nodes < 2) return bad("no words");
  if (s.size() != 20 + static_cast<size_t>(n_nodes) * kNodeBytes)
    return bad("size " + std::to_string(s.size()) + " bytes does not match " +
               std::to_string(n_nodes) + " nodes");
  Vocabulary v;
  v.branching_ = k;
  v.depth_ = depth;
  v.nodes_.resize(n_nodes);
  const char* p = s.data() + 20;
  for (int i = 0; i < n_nodes; ++i, p += kNodeBytes) {
    Node& n = v.nodes_[i];
    int32_t parent;
    uint8_t is_word;
    std::memcpy(&parent, p, 4);
    std::memcpy(&n.weight, p + 4, 8);
    std::memcpy(&is_word, p + 12, 1);
    std::memcpy(n.centre.data(), p + 13, 32);
    if ((i == 0) != (parent < 0) || parent >= i)
      return bad("node " + std::to_string(i) + " has parent " + std::to_string(parent));
    if (!(std::isfinite(n.weight) && n.weight >= 0))
      return bad("node " + std::to_string(i) + " has weight " + std::to_string(n.weight));
    n.parent = parent;
    if (i > 0) {
      n.level = v.nodes_[parent].level + 1;
      if (n.level > depth) return bad("node " + std::to_string(i) + " deeper than the depth");
      v.nodes_[parent].children.push_back(i);
      if (v.nodes_[parent].children.size() > static_cast<size_t>(k))
        return bad("node " + std::to_string(parent) + " has more than " + std::to_string(k) +
                   " children");
    }
    n.word = is_word;  // checked below
  }
  for (int i = 0; i < n_nodes; ++i) {
    const bool leaf = i > 0 && v.nodes_[i].children.empty();
    if (leaf != (v.nodes_[i].word == 1))
      return bad("node " + std::to_string(i) + " is marked a word but is not a leaf, or not");
  }
  v.NumberWords();
  *out = std::move(v);
  return Status::Ok();
}

}  // namespace sdslam
