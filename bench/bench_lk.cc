// Per-track cost of the photometric trackers and of OpenCV's LK on the same images, window
// and levels (11x11, 5 levels, 10 iterations, 200 tracks, 640x480 mandala frames), and SSIM
// per patch. Errors against the ground truth are reported next to the speed.
//   build/bin/bench_lk --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/image.h"
#include "core/random.h"
#include "io/sequence.h"
#include "sim/synthesize.h"
#include "slam/photometric/lk_tracker.h"
#include "slam/photometric/opencv_lk.h"
#include "slam/photometric/ssim.h"

namespace sdslam {
namespace {

// Two consecutive frames of a mandala sequence and 200 visible ground-truth tracks.
struct Fixture {
  cv::Mat ref_bgr, cur_bgr;
  std::vector<Eigen::Vector2d> ref_uv, cur_uv;
  static const Fixture& Get() {
    static std::unique_ptr<Fixture> f;
    if (f) return *f;
    f = std::make_unique<Fixture>();
    const std::string dir = (std::filesystem::temp_directory_path() / "sdslam_bench_lk").string();
    std::filesystem::remove_all(dir);
    SceneOptions o;
    o.scene = "mandala";
    o.level = 3;
    o.frames = 2;
    FolderSequenceWriter w(dir);
    SDSLAM_CHECK(SynthesizeSequence(o, &w, nullptr, nullptr).ok());
    SequenceReader seq;
    SDSLAM_CHECK(seq.Open(dir).ok());
    SDSLAM_CHECK(seq.LoadImage(0, &f->ref_bgr).ok());
    SDSLAM_CHECK(seq.LoadImage(1, &f->cur_bgr).ok());
    std::vector<TrackRow> rows;
    SDSLAM_CHECK(seq.LoadTracks(&rows).ok());
    std::map<int, TrackRow> first;
    for (const TrackRow& r : rows)
      if (r.frame == 0 && r.visible) first[r.track_id] = r;
    for (const TrackRow& r : rows) {
      if (r.frame != 1 || !r.visible || !first.count(r.track_id) || f->ref_uv.size() >= 200)
        continue;
      const Eigen::Vector2d u = first[r.track_id].uv;
      if (u.x() < 8 || u.y() < 8 || u.x() > 631 || u.y() > 471) continue;
      f->ref_uv.push_back(u);
      f->cur_uv.push_back(r.uv);
    }
    std::filesystem::remove_all(dir);
    return *f;
  }
};

TrackerOptions Options(TrackerModel m) {
  TrackerOptions o;
  o.model = m;
  o.lk.window = 11;
  o.lk.levels = 5;
  o.lk.iterations = 10;
  return o;
}

void Report(benchmark::State& state, const std::vector<TrackResult>& res, const Fixture& f) {
  std::vector<double> err;
  double iterations = 0;
  std::map<std::string, int> lost;
  for (size_t i = 0; i < res.size(); ++i) {
    iterations += res[i].iterations;
    if (res[i].tracked())
      err.push_back((res[i].uv - f.cur_uv[i]).norm());
    else
      ++lost[TrackStatusName(res[i].status)];
  }
  state.counters["iterations"] = iterations / res.size();
  std::string label;
  for (const auto& [k, v] : lost) label += k + "=" + std::to_string(v) + " ";
  state.SetLabel(label);
  std::sort(err.begin(), err.end());
  const double per_iteration = static_cast<double>(state.iterations()) * res.size();
  state.counters["us_per_track"] =
      benchmark::Counter(per_iteration, benchmark::Counter::kIsRate | benchmark::Counter::kInvert,
                         benchmark::Counter::OneK::kIs1000);
  state.counters["tracks"] = static_cast<double>(res.size());
  state.counters["tracked"] = static_cast<double>(err.size());
  state.counters["median_err_px"] = err.empty() ? -1 : err[err.size() / 2];
  if (err.size() < res.size() * 8 / 10)
    state.SkipWithError("fewer than 80 % of the tracks were tracked");
}

// Our trackers: patches taken once from the reference frame; the timed loop tracks all of them
// into the current frame's pyramid (built once, as a system does per frame).
void BM_Track(benchmark::State& state, TrackerModel model) {
  const Fixture& f = Fixture::Get();
  const TrackerOptions o = Options(model);
  const ImagePyramid ref = BuildPyramid(f.ref_bgr, o.lk.levels, true);
  const ImagePyramid cur = BuildPyramid(f.cur_bgr, o.lk.levels, false);
  std::vector<ReferencePatch> patches(f.ref_uv.size());
  for (size_t i = 0; i < patches.size(); ++i)
    SDSLAM_CHECK(MakeReferencePatch(ref, f.ref_uv[i], 11, 5, &patches[i]));
  // The homography model gets the true local motion: here a translation to the true position.
  std::vector<Eigen::Matrix3d> H(patches.size(), Eigen::Matrix3d::Identity());
  for (size_t i = 0; i < H.size(); ++i) H[i].topRightCorner<2, 1>() = f.cur_uv[i] - f.ref_uv[i];
  std::vector<TrackResult> res(patches.size());
  for (auto _ : state)
    for (size_t i = 0; i < patches.size(); ++i)
      res[i] = TrackPatch(patches[i], cur, f.ref_uv[i],
                          model == TrackerModel::kHomography ? &H[i] : nullptr, o);
  Report(state, res, f);
}
BENCHMARK_CAPTURE(BM_Track, basic, TrackerModel::kBasic)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Track, gain_bias, TrackerModel::kGainBias)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Track, homography, TrackerModel::kHomography)->Unit(benchmark::kMicrosecond);

// OpenCV's LK on the same 8-bit images (pyramids built once, outside the loop, like ours).
void BM_TrackOpenCv(benchmark::State& state) {
  const Fixture& f = Fixture::Get();
  TrackerOptions o = Options(TrackerModel::kOpenCv);
  o.ssim.enabled = state.range(0) != 0;
  cv::Mat g0, g1;
  cv::cvtColor(f.ref_bgr, g0, cv::COLOR_BGR2GRAY);
  cv::cvtColor(f.cur_bgr, g1, cv::COLOR_BGR2GRAY);
  const auto p0 = BuildOpenCvPyramid(g0, o.lk), p1 = BuildOpenCvPyramid(g1, o.lk);
  const ImagePyramid ref = BuildPyramid(f.ref_bgr, 1, true),
                     cur = BuildPyramid(f.cur_bgr, 1, false);
  std::vector<ReferencePatch> patches(f.ref_uv.size());
  for (size_t i = 0; i < patches.size(); ++i)
    SDSLAM_CHECK(MakeReferencePatch(ref, f.ref_uv[i], 11, 1, &patches[i]));
  std::vector<TrackResult> res;
  if (!o.ssim.enabled) {
    // Plain calcOpticalFlowPyrLK: the reference point of the issue (about 4 us a track).
    std::vector<cv::Point2f> prev, next;
    for (const auto& u : f.ref_uv)
      prev.emplace_back(static_cast<float>(u.x()), static_cast<float>(u.y()));
    std::vector<uchar> status;
    std::vector<float> err;
    for (auto _ : state) {
      next = prev;
      cv::calcOpticalFlowPyrLK(
          p0, p1, prev, next, status, err, cv::Size(11, 11), 4,
          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.01),
          cv::OPTFLOW_USE_INITIAL_FLOW);
    }
    res.resize(prev.size());
    for (size_t i = 0; i < prev.size(); ++i) {
      res[i].uv = Eigen::Vector2d(next[i].x, next[i].y);
      res[i].status = status[i] ? TrackStatus::kTracked : TrackStatus::kLostNotConverged;
    }
  } else {
    for (auto _ : state) TrackWithOpenCv(p0, p1, patches, f.ref_uv, cur.levels[0], o, &res);
  }
  Report(state, res, f);
}
BENCHMARK(BM_TrackOpenCv)->ArgName("ssim")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// SSIM of an 11x11 patch: from the sums the gain/bias step has, and computed directly.
void BM_SsimFromSums(benchmark::State& state) {
  Rng rng(1);
  std::vector<SsimSums> sums(256);
  for (auto& s : sums)
    s = {121,
         rng.Uniform(1e4, 2e4),
         rng.Uniform(1e4, 2e4),
         rng.Uniform(1e6, 2e6),
         rng.Uniform(1e6, 2e6),
         rng.Uniform(1e6, 2e6)};
  size_t i = 0;
  double acc = 0;
  for (auto _ : state) {
    acc += SsimCorrected(sums[i++ & 255], 1.1, -3.0);
    benchmark::DoNotOptimize(acc);
  }
}
BENCHMARK(BM_SsimFromSums);

void BM_SsimDirect(benchmark::State& state) {
  Rng rng(2);
  std::vector<float> x(121), y(121);
  for (size_t k = 0; k < 121; ++k) {
    x[k] = static_cast<float>(rng.Uniform(0, 255));
    y[k] = static_cast<float>(rng.Uniform(0, 255));
  }
  double acc = 0;
  for (auto _ : state) {
    acc += Ssim(x.data(), y.data(), 121);
    benchmark::DoNotOptimize(acc);
  }
}
BENCHMARK(BM_SsimDirect);

}  // namespace
}  // namespace sdslam

BENCHMARK_MAIN();
