#include "slam/photometric/options.h"

#include <sstream>

namespace sdslam {

const char* TrackerModelName(TrackerModel m) {
  switch (m) {
    case TrackerModel::kBasic: return "basic";
    case TrackerModel::kGainBias: return "gain-bias";
    case TrackerModel::kHomography: return "homography";
    case TrackerModel::kOpenCv: return "opencv";
  }
  return "?";
}

bool ParseTrackerModel(const std::string& name, TrackerModel* m) {
  for (TrackerModel t : {TrackerModel::kBasic, TrackerModel::kGainBias, TrackerModel::kHomography, TrackerModel::kOpenCv})
    if (name == TrackerModelName(t)) {
      *m = t;
      return true;
    }
  return false;
}

namespace {
bool Fail(std::string* why, const std::string& s) {
  if (why) *why = s;
  return false;
}
}  // namespace

bool LkOptions::Check(std::string* why) const {
  if (window < 3 || window > 31 || window % 2 == 0) return Fail(why, "window " + std::to_string(window) + " must be odd, 3..31");
  if (levels < 1 || levels > 8) return Fail(why, "levels " + std::to_string(levels) + " out of range 1..8");
  if (iterations < 1 || iterations > 1000) return Fail(why, "iterations " + std::to_string(iterations) + " out of range 1..1000");
  if (!(epsilon > 0)) return Fail(why, "epsilon must be > 0");
  if (!(min_eigenvalue >= 0)) return Fail(why, "min eigenvalue must be >= 0");
  if (!(max_final_step > 0)) return Fail(why, "max final step must be > 0");
  if (!(min_gain > 0) || !(max_gain > min_gain)) return Fail(why, "gain range must satisfy 0 < min < max");
  return true;
}

bool SsimOptions::Check(std::string* why) const {
  if (!(threshold >= -1) || threshold > 1 || !(local_map_threshold >= -1) || local_map_threshold > 1) {
    std::ostringstream s;
    s << "ssim threshold " << threshold << " out of range -1..1";
    return Fail(why, s.str());
  }
  return true;
}

bool TrackerOptions::Check(std::string* why) const { return lk.Check(why) && ssim.Check(why); }

}  // namespace sdslam
