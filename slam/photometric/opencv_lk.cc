#include "slam/photometric/opencv_lk.h"

#include <opencv2/video/tracking.hpp>

namespace sdslam {

std::vector<cv::Mat> BuildOpenCvPyramid(const cv::Mat& gray8, const LkOptions& lk) {
  std::vector<cv::Mat> pyr;
  cv::buildOpticalFlowPyramid(gray8, pyr, cv::Size(lk.window, lk.window), lk.levels - 1, true);
  return pyr;
}

void TrackWithOpenCv(const std::vector<cv::Mat>& ref_pyramid,
                     const std::vector<cv::Mat>& cur_pyramid,
                     const std::vector<ReferencePatch>& patches,
                     const std::vector<Eigen::Vector2d>& uv_init, const cv::Mat& cur_level0,
                     const TrackerOptions& o, std::vector<TrackResult>* results) {
  const size_t n = patches.size();
  results->assign(n, TrackResult());
  if (n == 0) return;
  std::vector<cv::Point2f> prev(n), next(n);
  for (size_t i = 0; i < n; ++i) {
    prev[i] = cv::Point2f(static_cast<float>(patches[i].uv_ref.x()),
                          static_cast<float>(patches[i].uv_ref.y()));
    next[i] = cv::Point2f(static_cast<float>(uv_init[i].x()), static_cast<float>(uv_init[i].y()));
  }
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(ref_pyramid, cur_pyramid, prev, next, status, err,
                           cv::Size(o.lk.window, o.lk.window), o.lk.levels - 1,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                            o.lk.iterations, o.lk.epsilon),
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  const int h = o.lk.window / 2;
  for (size_t i = 0; i < n; ++i) {
    TrackResult& r = (*results)[i];
    r.uv = Eigen::Vector2d(next[i].x, next[i].y);
    if (!status[i]) {
      r.status = TrackStatus::kLostNotConverged;
      continue;
    }
    if (!(r.uv.x() >= h && r.uv.y() >= h && r.uv.x() <= cur_level0.cols - 1 - h &&
          r.uv.y() <= cur_level0.rows - 1 - h)) {
      r.status = TrackStatus::kLostOutOfImage;
      continue;
    }
    r.ssim = PatchSsim(patches[i], cur_level0, r.uv, &r.gain, &r.bias);
    r.status = (o.ssim.enabled && r.ssim < o.ssim.threshold) ? TrackStatus::kRejectedSsim
                                                             : TrackStatus::kTracked;
  }
}

}  // namespace sdslam
