#include "experiments/lk_seeds.h"

#include <opencv2/core.hpp>

namespace sdslam {

Status LkSeeds::Start(const SequenceReader& seq, int first,
                      const std::vector<Eigen::Vector2d>& seeds, const TrackerOptions& tracker) {
  tracker_ = tracker;
  cv::Mat img;
  SDSLAM_RETURN_IF_ERROR(seq.LoadImage(first, &img));
  const ImagePyramid pyr = BuildPyramid(img, tracker_.lk.levels, true);
  patches_.assign(seeds.size(), ReferencePatch());
  uv_ = seeds;
  alive_.assign(seeds.size(), false);
  for (size_t i = 0; i < seeds.size(); ++i)
    alive_[i] =
        MakeReferencePatch(pyr, uv_[i], tracker_.lk.window, tracker_.lk.levels, &patches_[i]);
  return Status::Ok();
}

Status LkSeeds::Track(const SequenceReader& seq, int frame) {
  cv::Mat img;
  SDSLAM_RETURN_IF_ERROR(seq.LoadImage(frame, &img));
  const ImagePyramid pyr = BuildPyramid(img, tracker_.lk.levels, false);
  for (size_t i = 0; i < patches_.size(); ++i) {
    if (!alive_[i]) continue;
    const TrackResult tr = TrackPatch(patches_[i], pyr, uv_[i], nullptr, tracker_);
    if (!tr.tracked()) {
      alive_[i] = false;
      continue;
    }
    uv_[i] = tr.uv;
  }
  return Status::Ok();
}

}  // namespace sdslam
