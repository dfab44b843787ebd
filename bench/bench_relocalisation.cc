// Relocalisation's costs: a lost frame's query against a place database of 100 keyframes
// (bag-of-words transform, inverted-index scoring, descriptor matching to the best candidates'
// points) with the shipped vocabulary, ORB extraction of a 640x480 frame, and PnP with RANSAC
// and its refinement on 150 correspondences of which 30 % are outliers.
//   build/bin/bench_relocalisation --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "slam/relocalization/relocaliser.h"
#include "tests/vocabulary_util.h"

namespace sdslam {
namespace {

cv::Mat Texture(int seed) {
  cv::Mat noise(480, 640, CV_8UC1), img;
  cv::setRNGSeed(seed);
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, img, cv::Size(0, 0), 2.5);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  return img;
}

// 100 keyframes of different textures, every third feature linked to a point.
const Relocaliser& Database() {
  static Relocaliser* r = [] {
    auto* rel = new Relocaliser(testing::ShippedVocabulary(), RelocalisationOptions());
    for (int k = 0; k < 100; ++k) {
      const OrbFeatures f = OrbFeatures::Extract(Texture(k), cv::Mat(), OrbOptions());
      std::vector<long> link(f.size(), -1);
      for (int i = 0; i < f.size(); i += 3) link[i] = 1000L * k + i;
      rel->AddKeyframe(k, f, link);
    }
    return rel;
  }();
  return *r;
}

void BM_QueryDatabaseOf100(benchmark::State& state) {
  const Relocaliser& db = Database();
  cv::Mat moved;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 12, 0, 1, -7);
  cv::warpAffine(Texture(42), moved, M, cv::Size(640, 480), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const OrbFeatures f = OrbFeatures::Extract(moved, cv::Mat(), OrbOptions());
  size_t matches = 0;
  for (auto _ : state) {
    const std::vector<RelocalisationCandidate> c = db.Candidates(f);
    matches = c.empty() ? 0 : c[0].matches.size();
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["best_candidate_matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_QueryDatabaseOf100)->Unit(benchmark::kMillisecond);

void BM_OrbExtract640x480(benchmark::State& state) {
  const cv::Mat img = Texture(7);
  for (auto _ : state) {
    const OrbFeatures f = OrbFeatures::Extract(img, cv::Mat(), OrbOptions());
    benchmark::DoNotOptimize(f.size());
  }
}
BENCHMARK(BM_OrbExtract640x480)->Unit(benchmark::kMillisecond);

void BM_PnpRansac150(benchmark::State& state) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const Rigid3d T(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized())),
                  Eigen::Vector3d(0.05, -0.02, 0.3));
  std::vector<Eigen::Vector3d> world;
  std::vector<Eigen::Vector2d> xn;
  for (int i = 0; i < 150; ++i) {
    const Eigen::Vector3d pc(0.3 * u(rng), 0.2 * u(rng), 1.0 + 0.1 * u(rng));
    world.push_back(T.Inverse() * pc);
    Eigen::Vector2d x = pc.head<2>() / pc.z();
    if (i % 10 < 3) x += Eigen::Vector2d(0.2 * u(rng), 0.2 * u(rng));  // outliers
    xn.push_back(x);
  }
  int inliers = 0;
  for (auto _ : state) {
    const PnpResult r = SolvePnpRansac(world, xn, 6.0 / 512, 300, 12);
    inliers = static_cast<int>(r.inliers.size());
    benchmark::DoNotOptimize(r.cam_from_world);
  }
  state.counters["inliers"] = inliers;
}
BENCHMARK(BM_PnpRansac150)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sdslam

BENCHMARK_MAIN();
