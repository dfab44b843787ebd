// The place-recognition database of the keyframes (paper III-C): their bag-of-words vectors
// with an inverted index (word -> the entries that have it), so that a query visits only the
// entries sharing a word with it, scored by the L1 similarity (BowScore).
#pragma once

#include <utility>
#include <vector>

#include "slam/features/vocabulary.h"

namespace sdslam {

struct PlaceMatch {
  int entry = 0;
  double score = 0;
};

class PlaceDatabase {
 public:
  // Adds an entry (numbered 0, 1, ... in the order added) and returns its number.
  int Add(const BowVector& v);
  void Clear();
  int size() const { return static_cast<int>(entries_.size()); }
  const BowVector& entry(int i) const { return entries_[i]; }
  // The entries sharing a word with `q`, best first (ties: the lower number), at most
  // `max_results` (0: all), with score >= `min_score`.
  std::vector<PlaceMatch> Query(const BowVector& q, int max_results, double min_score = 0) const;

 private:
  std::vector<BowVector> entries_;
  std::vector<std::vector<std::pair<int, double>>> inverted_;  // word -> (entry, weight)
};

}  // namespace sdslam
