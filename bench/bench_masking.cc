// Masking's cost per 640x480 frame: the shipped tool segmenter through OpenCV's dnn (resize,
// forward at its input size, upsampling and threshold; dnn runs threads, so real time), and
// the border and bright filters.
//   build/bin/bench_masking --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include <opencv2/core.hpp>

#include "slam/masking/masks.h"

namespace sdslam {
namespace {

cv::Mat Frame() {
  cv::Mat img(480, 640, CV_8UC3);
  cv::setRNGSeed(4);
  cv::randu(img, 0, 255);
  return img;
}

void BM_CnnMask640x480(benchmark::State& state) {
  ToolSegmenter s;
  std::string dir = SDSLAM_SOURCE_DIR;
  dir.append("/assets/models/tool_segmenter");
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
BENCHMARK(BM_CnnMask640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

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

}  // namespace
}  // namespace sdslam

BENCHMARK_MAIN();
