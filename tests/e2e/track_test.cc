// The point-tracking bench on generated sequences: the claims of the paper's section III-A,
// measured against ground-truth tracks.
#include <gtest/gtest.h>

#include <map>

#include "experiments/track_experiment.h"
#include "sim/synthesize.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::TempDir;

class TrackBench : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = new TempDir(); }
  static void TearDownTestSuite() { delete dir_; }

  static const SequenceReader& Sequence(const std::string& scene, int level, int frames,
                                        int tools) {
    const std::string name = scene + std::to_string(level) + "_" + std::to_string(tools);
    auto it = cache_.find(name);
    if (it != cache_.end()) return it->second;
    SceneOptions o;
    o.scene = scene;
    o.level = level;
    o.frames = frames;
    o.tools = tools;
    o.seed = 1;
    FolderSequenceWriter w(*dir_ / name);
    EXPECT_TRUE(SynthesizeSequence(o, &w, nullptr, nullptr).ok());
    SequenceReader& r = cache_[name];
    EXPECT_TRUE(r.Open(*dir_ / name).ok());
    return r;
  }

  static PointTrackingMetrics Track(const SequenceReader& seq, TrackerModel model, bool ssim,
                                    int frames = 0) {
    TrackExperimentOptions o;
    o.tracker.model = model;
    o.tracker.ssim.enabled = ssim;
    o.max_frames = frames;
    TrackExperimentResult r;
    EXPECT_TRUE(RunTrackExperiment(seq, o, &r).ok());
    return r.metrics;
  }

  static TempDir* dir_;
  static std::map<std::string, SequenceReader> cache_;
};
TempDir* TrackBench::dir_ = nullptr;
std::map<std::string, SequenceReader> TrackBench::cache_;

// organ: camera light with inverse-square falloff, low texture. A patch is taken once from its
// seed frame, so as the camera approaches (up to 0.6 % scale change a frame) a translation-only
// patch degrades with age: the error is measured over the first 10 frames, survival over 20.
TEST_F(TrackBench, OrganGainBiasIsSubPixelAndOutlivesBasic) {
  const SequenceReader& seq = Sequence("organ", 2, 25, 0);
  const PointTrackingMetrics gb10 = Track(seq, TrackerModel::kGainBias, true, 10);
  const PointTrackingMetrics basic10 = Track(seq, TrackerModel::kBasic, true, 10);
  ASSERT_GT(gb10.instances, 50);
  EXPECT_LE(gb10.median_error_px, 0.1);
  EXPECT_GT(basic10.median_error_px, 3 * gb10.median_error_px);
  const PointTrackingMetrics gb = Track(seq, TrackerModel::kGainBias, true, 20);
  const PointTrackingMetrics basic = Track(seq, TrackerModel::kBasic, true, 20);
  EXPECT_GE(gb.survival, 1.5 * basic.survival)
      << "gain-bias " << gb.survival << " basic " << basic.survival;
  // The homography model, which absorbs the scale change, stays accurate for longer.
  EXPECT_LT(Track(seq, TrackerModel::kHomography, true, 20).median_error_px, gb.median_error_px);
}

// heart with two tools crossing the view: SSIM rejects patches that a tool has covered.
TEST_F(TrackBench, HeartSsimHalvesTheFalseTrackRate) {
  const SequenceReader& seq = Sequence("heart", 2, 90, 2);
  for (TrackerModel m : {TrackerModel::kGainBias, TrackerModel::kOpenCv}) {
    const PointTrackingMetrics with = Track(seq, m, true), without = Track(seq, m, false);
    ASSERT_GE(without.false_track_rate * without.reported_pairs, 8)
        << TrackerModelName(m) << ": too few false tracks to measure";
    EXPECT_LE(with.false_track_rate, 0.5 * without.false_track_rate) << TrackerModelName(m);
  }
}

// mandala level 3: the per-point homography keeps patches matched through the view change.
TEST_F(TrackBench, MandalaHomographySurvivesAtLeastAsLongAsGainBias) {
  const SequenceReader& seq = Sequence("mandala", 3, 45, 0);
  const PointTrackingMetrics h = Track(seq, TrackerModel::kHomography, true);
  const PointTrackingMetrics gb = Track(seq, TrackerModel::kGainBias, true);
  ASSERT_GT(h.instances, 200);
  EXPECT_GE(h.survival, gb.survival);
  EXPECT_LT(h.median_error_px, gb.median_error_px);
}

TEST_F(TrackBench, ErrorsAreReported) {
  TrackExperimentOptions o;
  o.tracker.lk.window = 4;
  TrackExperimentResult r;
  const Status st = RunTrackExperiment(Sequence("organ", 2, 25, 0), o, &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("tracker.lk.window must be odd, 3..31, not 4"), std::string::npos);
}

}  // namespace
}  // namespace sdslam
