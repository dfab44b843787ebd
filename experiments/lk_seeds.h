// Ground-truth seeds tracked by the LK tracker through a sequence, for the experiments that
// compare an algorithm on exact correspondences with the same algorithm on tracked ones.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/status.h"
#include "io/sequence.h"
#include "slam/photometric/lk_tracker.h"

namespace sdslam {

// The seeds' patches are taken once from frame `first`; Track(f) moves every live seed from
// where it was to frame f (call it with increasing frames). A seed whose patch could not be
// taken, or that the tracker drops, stays lost.
class LkSeeds {
 public:
  Status Start(const SequenceReader& seq, int first, const std::vector<Eigen::Vector2d>& seeds,
               const TrackerOptions& tracker);
  Status Track(const SequenceReader& seq, int frame);
  const std::vector<Eigen::Vector2d>& uv() const { return uv_; }
  const std::vector<bool>& alive() const { return alive_; }

 private:
  TrackerOptions tracker_;
  std::vector<ReferencePatch> patches_;
  std::vector<Eigen::Vector2d> uv_;
  std::vector<bool> alive_;
};

}  // namespace sdslam
