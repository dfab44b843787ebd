// Shape-from-template on generated mandala sequences, scored by the evaluator: the claims of
// the deformable-tracking issue, with ground-truth correspondences and 0.5 px noise.
#include <gtest/gtest.h>

#include <map>

#include "eval/evaluate.h"
#include "experiments/sft_experiment.h"
#include "sim/synthesize.h"
#include "tests/sequence_cache.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

class SftBench : public ::testing::Test {
 protected:
  // Sequences of 45 frames, cached by level; `frames` > 45 are keyed apart.
  static const SequenceReader& Mandala(int level, int frames = 45) {
    const int key = level + 100 * (frames == 45 ? 0 : frames);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    SceneOptions o;
    o.scene = "mandala";
    o.level = level;
    o.frames = frames;
    o.seed = 1;
    // Shared with the suite's other test processes (tests/sequence_cache.h).
    const std::string path = testing::CachedSequence(
        "sft_mandala" + std::to_string(level) + "_" + std::to_string(frames),
        [&](const std::string& dir) {
          FolderSequenceWriter w(dir);
          return SynthesizeSequence(o, &w, nullptr, nullptr).ok();
        });
    EXPECT_FALSE(path.empty());
    EXPECT_TRUE(cache_[key].Open(path).ok());
    return cache_[key];
  }

  struct Score {
    double rmse_mm, ate_mm, path_m;
    double camera_surface_mm = 0, floor_mm = 0;
    double floor_camera_mm = 0, gauge_ate_mm = 0;
  };
  static Score Run(int level, SftExperimentOptions o = Defaults(), bool expect_no_loss = true,
                   int frames = 45) {
    const SequenceReader& seq = Mandala(level, frames);
    SftExperimentResult r;
    EXPECT_TRUE(RunSftExperiment(seq, o, &r).ok());
    if (expect_no_loss) {
      EXPECT_EQ(r.lost_frames, 0);
    }
    r.run.dir = "run";
    EvaluationResult e;
    EXPECT_TRUE(EvaluateRun(seq, r.run, EvaluateOptions(), &e).ok());
    if (expect_no_loss) {
      EXPECT_EQ(e.frames_evaluated, frames) << "level " << level;
    }
    return {e.rmse_mm,
            e.ate_rmse_mm.value_or(1e9),
            r.path_length_m,
            e.camera_surface_rmse_mm.value_or(1e9),
            r.representation_rmse_mm,
            r.representation_camera_rmse_mm,
            r.gauge_ate_mm};
  }
  static SftExperimentOptions Defaults() {
    SftExperimentOptions o;
    o.noise_px = 0.5;
    return o;
  }

  static std::map<int, SequenceReader> cache_;
};
std::map<int, SequenceReader> SftBench::cache_;

TEST_F(SftBench, ErrorGrowsWithTheLevelWithinTheBounds) {
  const Score l0 = Run(0), l2 = Run(2), l4 = Run(4);
  EXPECT_LE(l0.rmse_mm, 2.0);
  EXPECT_LE(l4.rmse_mm, 10.0);
  EXPECT_LT(l0.rmse_mm, l2.rmse_mm);
  EXPECT_LT(l2.rmse_mm, l4.rmse_mm);
  // On the rigid cloth the trajectory is within 1 % of the camera's path length.
  EXPECT_LE(l0.ate_mm, 0.01 * 1000 * l0.path_m) << "path " << l0.path_m << " m";
  // The camera against the surface it sees (gauge-free) at level 2, where the world-frame ATE
  // also carries the deforming scene's unobservable placement (README; measured over these
  // 45 frames: see the failure message).
  EXPECT_LE(l2.camera_surface_mm, 0.01 * 1000 * l2.path_m)
      << "camera_surface " << l2.camera_surface_mm << " mm, ATE " << l2.ate_mm << " mm, path "
      << l2.path_m << " m";
  // The template's floor: exact on the rigid cloth (the template is its true surface), then
  // growing with the waves, and never above what the optimiser reaches.
  EXPECT_LT(l0.floor_mm, 0.01);
  EXPECT_GT(l4.floor_mm, l2.floor_mm);
  EXPECT_GT(l2.floor_mm, 0.3);
  EXPECT_LT(l4.floor_mm, l4.rmse_mm);
}

// What the images allow. On the rigid cloth without noise everything is exact: the best nodes
// are the template, the camera on them is the true one, the gauge does not move, and the
// energy's minimum (oracle start) is the truth. On the waving cloth the camera on the best
// nodes stays sub-millimetre while a perfect estimator held near rest is off by the gauge, and
// the optimiser started at the truth stays near it.
TEST_F(SftBench, FloorsOfTheCameraAndTheGauge) {
  SftExperimentOptions exact;
  const Score rigid = Run(0, exact);
  exact.oracle_start = true;
  exact.sft.camera_prior.setZero();  // it pulls toward no motion: 0.37 mm here
  const Score rigid_oracle = Run(0, exact);
  EXPECT_LT(rigid.floor_camera_mm, 0.01);
  EXPECT_LT(rigid.gauge_ate_mm, 1e-4);
  EXPECT_LT(rigid_oracle.rmse_mm, 0.05);
  EXPECT_LT(rigid_oracle.ate_mm, 0.05);

  SftExperimentOptions oracle = Defaults();
  oracle.oracle_start = true;
  const Score l2 = Run(2), l2_oracle = Run(2, oracle);
  EXPECT_LT(l2.floor_camera_mm, 1.0);
  EXPECT_GT(l2.gauge_ate_mm, 5 * l2.floor_camera_mm)
      << "gauge " << l2.gauge_ate_mm << " mm, camera on the floor " << l2.floor_camera_mm;
  EXPECT_LT(l2_oracle.rmse_mm, 1.2 * l2.rmse_mm)
      << "oracle start " << l2_oracle.rmse_mm << " mm, tracking " << l2.rmse_mm;
  EXPECT_GT(l2_oracle.rmse_mm, l2.floor_mm);
}

// Level 4 over the generator's default length (300 frames), where one start slides into a
// tilted local minimum around frames 150-175 (11.6 mm; README): with the second start the
// bound holds and the camera stays within ~1 % of the path against the surface it sees
// (measured 8.3-8.5 mm and 0.97-0.99 % over four noise seeds). Not shortened: over 200 frames
// the camera figure is 1.18 % of the shorter path, too close to the bound to be a test.
TEST_F(SftBench, LevelFourOverTheDefaultLengthStaysWithinTheBound) {
  const Score l4 = Run(4, Defaults(), true, 300);
  EXPECT_LE(l4.rmse_mm, 10.0);
  EXPECT_LE(l4.camera_surface_mm, 0.012 * 1000 * l4.path_m)
      << "camera_surface " << l4.camera_surface_mm << " mm, path " << l4.path_m << " m";
}

TEST_F(SftBench, GrossOutliersCostLittle) {
  for (int level : {0, 4}) {
    SftExperimentOptions o = Defaults();
    o.outliers = 0.2;
    const Score clean = Run(level), dirty = Run(level, o);
    EXPECT_LE(dirty.rmse_mm, 1.3 * clean.rmse_mm) << "level " << level;
  }
}

TEST_F(SftBench, StretchingAndBendingEachDoTheirJob) {
  const Score full = Run(4);
  SftExperimentOptions no_stretch = Defaults();
  no_stretch.sft.stretch_weight = 0;
  EXPECT_GT(Run(4, no_stretch, false).rmse_mm, 2 * full.rmse_mm);
  // Bending carries the shape into faces no point observes: 40 points on 162 faces. Measured
  // with one start: the second start's blend toward rest also holds unobserved faces, which
  // would hide part of what bending does (with it: 7.8 against 9.3 mm).
  SftExperimentOptions sparse = Defaults(), sparse_no_bend = Defaults();
  sparse.max_points = sparse_no_bend.max_points = 40;
  sparse.sft.restart_blend = sparse_no_bend.sft.restart_blend = 0;
  sparse_no_bend.sft.bending = BendingForm::kNone;
  const Score with = Run(4, sparse, false),
              without = Run(4, sparse_no_bend, false);  // few points: some frames < 20
  EXPECT_GT(without.rmse_mm, 1.2 * with.rmse_mm)
      << "with bending " << with.rmse_mm << " without " << without.rmse_mm;
}

}  // namespace
}  // namespace sdslam
