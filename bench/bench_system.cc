// Per-frame tracking latency of the whole system at 640x480: a 150-frame mandala sequence
// (level 2) generated once in memory, run through the System in the parallel mode (mapping in
// its own thread) and in the sequential mode (mapping inside the tracking call). Counters:
// median and 95th percentile of the per-frame time after initialisation (the frame that
// initialises excluded), the median of each
// stage, and the mapping time per keyframe job; and the pause of the plane start's NRSfM rival.
//   build/bin/bench_system --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "io/sequence.h"
#include "sim/synthesize.h"
#include "slam/system/system.h"
#include "tests/vocabulary_util.h"

namespace sdslam {
namespace {

const MemorySequence& Sequence() {
  static MemorySequence* sink = [] {
    auto* s = new MemorySequence();
    s->images_only = true;
    SceneOptions o;
    o.scene = "mandala";
    o.level = 2;
    o.frames = 150;
    o.seed = 1;
    if (!SynthesizeSequence(o, s, nullptr, nullptr).ok()) std::abort();
    return s;
  }();
  return *sink;
}

double Median(std::vector<double> v, double q = 0.5) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

void RunSystem(benchmark::State& state, bool sequential, KeyframePolicy policy) {
  const MemorySequence& seq = Sequence();
  std::vector<double> total, lk, opt1, search, opt2, key;
  double mapping_ms = 0;
  int jobs = 0, lost = 0, untracked = 0;
  for (auto _ : state) {
    SystemOptions o;
    o.sequential = sequential;
    o.keyframes.policy = policy;
    System system(seq.info.camera, o, testing::ShippedVocabulary());
    bool initialised = false;
    for (size_t i = 0; i < seq.frames.size(); ++i) {
      FrameResult r;
      if (!system
               .Track(static_cast<int>(i), seq.frames[i].timestamp, seq.frames[i].image, cv::Mat(),
                      &r)
               .ok())
        std::abort();
      // Not the frames before initialisation, nor the one that runs it (NRSfM and the replay).
      if (r.state == TrackingState::kNotInitialized) {
        untracked += initialised;  // after initialisation a frame is tracked or lost
        continue;
      }
      lost += r.state == TrackingState::kLost;
      if (!initialised) {
        initialised = true;
        continue;
      }
      total.push_back(r.ms.total);
      lk.push_back(r.ms.lk);
      opt1.push_back(r.ms.opt1);
      search.push_back(r.ms.search);
      opt2.push_back(r.ms.opt2);
      key.push_back(r.ms.keyframe);
    }
    system.Finish();
    mapping_ms += system.stats().mapping_ms_total;
    jobs += static_cast<int>(system.stats().mapping_log.size());
  }
  // A latency of a system that does not track is no figure: this sequence is tracked in full.
  if (lost > 0 || untracked > 0 || total.empty()) {
    state.SkipWithError(("the system lost " + std::to_string(lost) + " frames (" +
                         std::to_string(untracked) + " not initialised after it was)")
                            .c_str());
    return;
  }
  state.counters["median_ms"] = Median(total);
  state.counters["p95_ms"] = Median(total, 0.95);
  state.counters["lk_ms"] = Median(lk);
  state.counters["opt1_ms"] = Median(opt1);
  state.counters["search_ms"] = Median(search);
  state.counters["opt2_ms"] = Median(opt2);
  state.counters["keyframe_ms"] = Median(key, 0.95);
  state.counters["mapping_ms_per_job"] = jobs ? mapping_ms / jobs : 0;
}

// The default (adaptive keyframes) and the original's fixed rule, whose new template every 25
// frames keeps the mapping thread busy.
void BM_SystemParallel(benchmark::State& state) {
  RunSystem(state, false, KeyframePolicy::kAdaptive);
}
void BM_SystemSequential(benchmark::State& state) {
  RunSystem(state, true, KeyframePolicy::kAdaptive);
}
void BM_SystemParallelFixedKeyframes(benchmark::State& state) {
  RunSystem(state, false, KeyframePolicy::kFixed);
}
void BM_SystemSequentialFixedKeyframes(benchmark::State& state) {
  RunSystem(state, true, KeyframePolicy::kFixed);
}

BENCHMARK(BM_SystemParallel)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_SystemSequential)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_SystemParallelFixedKeyframes)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(BM_SystemSequentialFixedKeyframes)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

// The plane start's NRSfM rival (InitOptions::rival) costs one pause on the tracking thread, at
// the frame where its comparison runs (frame 20 by default: NRSfM with the refinement, two
// replays of 20 frames on two threads): frames 0-20, sequential, without it (0) and with it (1).
// Counter: that frame's time; the difference of the two is the comparison.
void BM_RivalComparison(benchmark::State& state) {
  const MemorySequence& seq = Sequence();
  std::vector<double> at;
  // The rival's comparison frame: the init.keyframes-th keyframe, init.keyframe_every apart.
  const SystemOptions defaults;
  const int compared = (defaults.init.keyframes - 1) * defaults.init.keyframe_every;
  for (auto _ : state) {
    SystemOptions o;
    o.sequential = true;
    o.init.rival = state.range(0) != 0;
    System system(seq.info.camera, o, testing::ShippedVocabulary());
    for (int i = 0; i <= compared; ++i) {
      FrameResult r;
      if (!system.Track(i, seq.frames[i].timestamp, seq.frames[i].image, cv::Mat(), &r).ok())
        std::abort();
      if (i == compared) at.push_back(r.ms.total);
    }
    system.Finish();
  }
  state.counters["compared_at_frame"] = compared;
  state.counters["frame_compared_ms"] = Median(at);
}
BENCHMARK(BM_RivalComparison)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace sdslam

BENCHMARK_MAIN();
