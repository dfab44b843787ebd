// Masking's cost per 640x480 frame: the shipped tool segmenter through OpenCV's dnn (resize,
// forward at its input size, upsampling and threshold; dnn runs threads, so real time), and
// the border and bright filters, and the edge-component rule.
//   build/bin/bench_masking --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "slam/masking/masks.h"

namespace sdslam {
namespace {

cv::Mat Frame() {
  cv::Mat img(480, 640, CV_8UC3);
  cv::setRNGSeed(4);
  cv::randu(img, 0, 255);
  return img;
}

void CnnMask(benchmark::State& state, const std::string& dir) {
  ToolSegmenter s;
  const Status st = LoadToolSegmenter(dir, &s);
  if (!st.ok()) {
    state.SkipWithError(st.message().c_str());
    return;
  }
  const auto p = MakeCnnMask(std::move(s), CnnMaskOptions());
  const cv::Mat img = Frame();
  cv::Mat m;
  for (auto _ : state) {
    if (!p->Compute(img, &m).ok()) std::abort();
    benchmark::DoNotOptimize(m.data);
  }
}
void BM_CnnMask640x480(benchmark::State& state) {
  CnnMask(state, std::string(SDSLAM_SOURCE_DIR) + "/assets/models/tool_segmenter");
}
BENCHMARK(BM_CnnMask640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// Another segmenter folder beside the shipped one, in the same run (a noisy machine: compare
// the two, e.g. with --benchmark_enable_random_interleaving=true): SDSLAM_BENCH_SEGMENTER=DIR.
void BM_CnnMask640x480_Other(benchmark::State& state) {
  const char* dir = std::getenv("SDSLAM_BENCH_SEGMENTER");
  if (!dir || !*dir) {
    state.SkipWithError("SDSLAM_BENCH_SEGMENTER is not set");
    return;
  }
  CnnMask(state, dir);
}
BENCHMARK(BM_CnnMask640x480_Other)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BorderAndBright640x480(benchmark::State& state) {
  BorderFilterOptions b;
  b.top = b.bottom = b.left = b.right = 8;
  b.dark_threshold = 12;
  std::vector<std::unique_ptr<MaskProvider>> p;
  p.push_back(MakeBorderFilter(b));
  p.push_back(MakeBrightFilter(BrightFilterOptions()));
  const cv::Mat img = Frame();
  cv::Mat m;
  for (auto _ : state) {
    if (!CombinedMask(p, img, &m).ok()) std::abort();
    benchmark::DoNotOptimize(m.data);
  }
}
BENCHMARK(BM_BorderAndBright640x480)->Unit(benchmark::kMillisecond);

// The edge-component rule alone (CnnMaskOptions::edge_margin) on a 640x480 mask with two tool
// shafts from the edge and 20 interior blobs, which it clears.
void BM_KeepEdgeComponents640x480(benchmark::State& state) {
  cv::Mat base = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::line(base, {0, 400}, {380, 250}, 255, 12);
  cv::line(base, {639, 60}, {300, 300}, 255, 9);
  for (int k = 0; k < 20; ++k)
    cv::circle(base, {60 + 27 * k, 80 + (k % 5) * 20}, 4 + k % 4, 255, cv::FILLED);
  cv::Mat m;
  for (auto _ : state) {
    base.copyTo(m);
    KeepEdgeComponents(2, &m);
    benchmark::DoNotOptimize(m.data);
  }
}
BENCHMARK(BM_KeepEdgeComponents640x480)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sdslam

BENCHMARK_MAIN();
