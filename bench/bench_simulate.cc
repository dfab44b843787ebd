// Generator speed: frames per second for `mandala` at 640x480 with all ground truth written,
// and the cost of its parts (deformation, rendering, writing).
//   build/bin/bench_simulate --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "io/sequence.h"
#include "sim/scene.h"
#include "sim/synthesize.h"

namespace sdslam {
namespace {

std::string TempPath(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("sdslam_bench_") + name)).string();
}

void BM_SimulateMandala(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  SceneOptions o;
  o.scene = "mandala";
  o.level = 3;
  o.frames = frames;
  const std::string dir = TempPath("mandala");
  SynthesisSummary summary;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    FolderSequenceWriter writer(dir);
    const Status st = SynthesizeSequence(o, &writer, nullptr, &summary);
    if (!st.ok()) {
      state.SkipWithError(st.message().c_str());
      break;
    }
  }
  std::filesystem::remove_all(dir);
  if (summary.mean_visible_tracks < 100)
    state.SkipWithError("too few visible tracks: ground truth broken?");
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(frames) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["visible_tracks"] = summary.mean_visible_tracks;
}
BENCHMARK(BM_SimulateMandala)->Arg(60)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

SceneParams MandalaParams() {
  SceneParams p;
  p.level = 3;
  p.frames = 300;
  return p;
}

void BM_DeformMandala(benchmark::State& state) {
  const auto scene = MakeScene("mandala", MandalaParams());
  MatrixX3d V;
  double t = 0;
  for (auto _ : state) {
    scene->Deform(t, &V);
    t += 1.0 / 30;
    benchmark::DoNotOptimize(V.data());
  }
  state.counters["vertices"] = static_cast<double>(V.rows());
}
BENCHMARK(BM_DeformMandala)->Unit(benchmark::kMicrosecond);

void BM_RenderMandalaFrame(benchmark::State& state) {
  const auto scene = MakeScene("mandala", MandalaParams());
  const Camera cam = MakeDefaultCamera(640, 480, 30);
  OffscreenRenderer r;
  if (!r.Init(cam, 4, 0.002f, 20.f).ok()) {
    state.SkipWithError("no OSMesa context");
    return;
  }
  const int tex = r.AddTexture(scene->texture());
  const TriangleMesh& rest = scene->rest();
  const Rigid3d cam_from_world = scene->WorldFromCam(0).Inverse();
  std::vector<float> pos, nrm, uv;
  const MatrixX3d N = VertexNormals(rest.V, rest.F);
  for (int i = 0; i < rest.num_vertices(); ++i) {
    const Eigen::Vector3d p = cam_from_world * Eigen::Vector3d(rest.V.row(i).transpose());
    const Eigen::Vector3d n = cam_from_world.rotation * Eigen::Vector3d(N.row(i).transpose());
    for (int k = 0; k < 3; ++k) {
      pos.push_back(static_cast<float>(p[k]));
      nrm.push_back(static_cast<float>(n[k]));
    }
    uv.push_back(static_cast<float>(rest.UV(i, 0)));
    uv.push_back(static_cast<float>(rest.UV(i, 1)));
  }
  std::vector<uint32_t> idx(rest.F.data(), rest.F.data() + rest.F.size());
  DrawItem it;
  it.positions = pos.data();
  it.normals = nrm.data();
  it.uvs = uv.data();
  it.num_vertices = rest.num_vertices();
  it.indices = idx.data();
  it.num_triangles = rest.num_faces();
  it.material.texture = tex;
  RenderOutput out;
  for (auto _ : state) r.Render({it}, scene->Light(0, scene->WorldFromCam(0)), 0.25f, &out);
  state.counters["triangles"] = rest.num_faces();
  if (cv::countNonZero(out.depth) < 640 * 480 / 2)
    state.SkipWithError("the cloth does not fill the view");
}
BENCHMARK(BM_RenderMandalaFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace sdslam

BENCHMARK_MAIN();
