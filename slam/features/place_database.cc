#include "slam/features/place_database.h"

#include <algorithm>

namespace sdslam {

int PlaceDatabase::Add(const BowVector& v) {
  const int id = static_cast<int>(entries_.size());
  entries_.push_back(v);
  for (const auto& [w, x] : v) {
    if (w >= static_cast<int>(inverted_.size())) inverted_.resize(w + 1);
    inverted_[w].emplace_back(id, x);
  }
  return id;
}

void PlaceDatabase::Clear() {
  entries_.clear();
  inverted_.clear();
}

std::vector<PlaceMatch> PlaceDatabase::Query(const BowVector& q, int max_results,
                                             double min_score) const {
  // The score is a sum over shared words of min(q_w, e_w): accumulated word by word.
  std::vector<double> score(entries_.size(), 0);
  std::vector<char> shares(entries_.size(), 0);
  for (const auto& [w, x] : q) {
    if (w >= static_cast<int>(inverted_.size())) continue;
    for (const auto& [e, y] : inverted_[w]) {
      score[e] += std::min(x, y);
      shares[e] = 1;
    }
  }
  std::vector<PlaceMatch> out;
  for (size_t e = 0; e < entries_.size(); ++e)
    if (shares[e] && score[e] >= min_score) out.push_back({static_cast<int>(e), score[e]});
  std::sort(out.begin(), out.end(), [](const PlaceMatch& a, const PlaceMatch& b) {
    return a.score != b.score ? a.score > b.score : a.entry < b.entry;
  });
  if (max_results > 0 && static_cast<int>(out.size()) > max_results) out.resize(max_results);
  return out;
}

}  // namespace sdslam
