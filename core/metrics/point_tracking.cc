#include "core/metrics/point_tracking.h"

#include <algorithm>

namespace sdslam {

PointTrackingMetrics ScorePointTracks(const std::vector<TrackInstance>& instances,
                                      const GroundTruthTracks& gt, double survival_threshold_px) {
  PointTrackingMetrics m;
  long within[5] = {0, 0, 0, 0, 0};
  std::vector<double> errors;
  double survival_sum = 0;
  int survival_count = 0;
  for (const TrackInstance& t : instances) {
    ++m.instances;
    int life = 0, survived = 0;
    bool failed = false;
    for (int f = t.seed_frame + 1; f < t.end_frame; ++f) {
      const size_t k = static_cast<size_t>(f - t.seed_frame - 1);
      const bool reported = k < t.reported.size() && t.reported[k];
      const bool visible = gt.Visible(f, t.track_id);
      if (reported) ++m.reported_pairs;
      if (!visible) continue;
      ++m.visible_pairs;
      ++life;
      double err = 1e30;
      if (reported) {
        err = (t.uv[k] - gt.Uv(f, t.track_id)).norm();
        errors.push_back(err);
        ++m.both_pairs;
        for (int d = 0; d < 5; ++d) within[d] += err < PointTrackingMetrics::kThresholds[d];
      }
      if (!failed && (!reported || err > survival_threshold_px)) failed = true;
      if (!failed) ++survived;
    }
    if (life > 0) {
      survival_sum += static_cast<double>(survived) / life;
      ++survival_count;
    }
  }
  long false_pairs = 0;
  for (const TrackInstance& t : instances)
    for (int f = t.seed_frame + 1; f < t.end_frame; ++f) {
      const size_t k = static_cast<size_t>(f - t.seed_frame - 1);
      if (k < t.reported.size() && t.reported[k] && !gt.Visible(f, t.track_id)) ++false_pairs;
    }
  for (int d = 0; d < 5; ++d) {
    m.pts_within[d] = m.visible_pairs ? static_cast<double>(within[d]) / m.visible_pairs : 0;
    m.pts_within_avg += m.pts_within[d] / 5;
  }
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    m.median_error_px = errors[errors.size() / 2];
  }
  m.survival = survival_count ? survival_sum / survival_count : 0;
  m.false_track_rate = m.reported_pairs ? static_cast<double>(false_pairs) / m.reported_pairs : 0;
  return m;
}

}  // namespace sdslam
