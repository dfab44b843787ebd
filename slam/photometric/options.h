// Options of the photometric trackers (paper section III-A, docs/photometric.md).
#pragma once

#include <string>

namespace sdslam {

// basic: eq. 1; gain-bias: eq. 2 (per-patch gain and bias solved jointly with the displacement);
// homography: eq. 3 (the reference patch warped by a per-point homography, plus gain and bias);
// opencv: cv::calcOpticalFlowPyrLK behind the same interface (the baseline).
enum class TrackerModel { kBasic, kGainBias, kHomography, kOpenCv };
const char* TrackerModelName(TrackerModel m);
bool ParseTrackerModel(const std::string& name, TrackerModel* m);

struct LkOptions {
  int window = 11;  // patch side, pixels, odd, 3..31
  int levels = 5;   // pyramid levels including full resolution, 1..8 (OpenCV maxLevel = levels - 1)
  int iterations = 10;           // Gauss-Newton iterations per level, >= 1
  double epsilon = 0.01;         // convergence: displacement step below this, pixels (of the level)
  double min_eigenvalue = 0.05;  // smallest eigenvalue of the patch's gradient matrix per pixel,
                                 // (grey levels / pixel)^2; below it the patch is untrackable
  double max_final_step =
      0.5;  // pixels: a last step larger than this at full resolution is not converged
  double min_gain = 0.2, max_gain = 5.0;  // plausible range of the patch gain alpha (eq. 2)
  bool Check(std::string* why) const;
};

struct SsimOptions {
  bool enabled = true;
  double threshold = 0.85;            // reject a frame-to-frame track below this SSIM
  double local_map_threshold = 0.75;  // the same when re-finding local-map points (homography LK)
  bool Check(std::string* why) const;
};

struct TrackerOptions {
  TrackerModel model = TrackerModel::kGainBias;
  LkOptions lk;
  SsimOptions ssim;
  bool Check(std::string* why) const;
};

}  // namespace sdslam
