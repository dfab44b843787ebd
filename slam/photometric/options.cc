#include "slam/photometric/options.h"

#include "core/check.h"
#include "core/enum_names.h"

namespace sdslam {

const char* TrackerModelName(TrackerModel m) {
  switch (m) {
    case TrackerModel::kBasic:
      return "basic";
    case TrackerModel::kGainBias:
      return "gain-bias";
    case TrackerModel::kHomography:
      return "homography";
    case TrackerModel::kOpenCv:
      return "opencv";
  }
  return "?";
}

bool ParseTrackerModel(const std::string& name, TrackerModel* m) {
  return ParseByName(name,
                     {TrackerModel::kBasic, TrackerModel::kGainBias, TrackerModel::kHomography,
                      TrackerModel::kOpenCv},
                     TrackerModelName, m);
}

bool LkOptions::Check(std::string* why) const {
  return CheckOption(window >= 3 && window <= 31 && window % 2 == 1,
                     "window must be odd, 3..31, not " + std::to_string(window), why) &&
         CheckOption(levels >= 1 && levels <= 8,
                     "levels must be in 1..8, not " + std::to_string(levels), why) &&
         CheckOption(iterations >= 1 && iterations <= 1000,
                     "iterations must be in 1..1000, not " + std::to_string(iterations), why) &&
         CheckOption(epsilon > 0, "epsilon must be > 0", why) &&
         CheckOption(min_eigenvalue >= 0, "min_eigenvalue must be >= 0", why) &&
         CheckOption(max_final_step > 0, "max_final_step must be > 0", why) &&
         CheckOption(min_gain > 0 && max_gain > min_gain,
                     "min_gain and max_gain must satisfy 0 < min < max", why);
}

bool SsimOptions::Check(std::string* why) const {
  // SSIM lies in [-1, 1]; a threshold below 0 would keep anti-correlated patches, which is no
  // check at all (turn SSIM off with enabled = false instead).
  return CheckInRange(threshold, 0, 1, "threshold", why) &&
         CheckInRange(local_map_threshold, 0, 1, "local_map_threshold", why);
}

bool TrackerOptions::Check(std::string* why) const {
  return CheckNested(lk, "lk", why) && CheckNested(ssim, "ssim", why);
}

}  // namespace sdslam
